// The chart side of the knitout commands (knitsim/stitch/chart.hpp), in a unit of its own.

#include <algorithm>
#include <sstream>

#include "command_knitout.hpp"
#include "knitsim/stitch/chart.hpp"
#include "knitsim/stitch/colorwork.hpp"
#include "knitsim/stitch/knitout_chart.hpp"

namespace knitsim::cli {

std::string chartCommandText(const knitout::StitchGraph& graph, const std::string& source,
                             bool bodyOnly) {
  const knitout::KnitoutChart chart = knitout::chartOf(graph, source);
  std::ostringstream out;
  out << "# " << source << ": " << chart.rows << " courses, needles " << chart.firstNeedle << ".."
      << chart.firstNeedle + chart.columns - 1 << " (column 1 = needle " << chart.firstNeedle
      << "); the last line is course " << (bodyOnly ? chart.castOnRows : 0) << '\n';
  if (chart.castOnRows > 0)
    out << "# cast-on: course" << (chart.castOnRows > 1 ? "s 0-" : " ") << chart.castOnRows - 1
        << (bodyOnly ? " (left out)" : "") << '\n';
  if (chart.bindOffRows > 0)
    out << "# bind-off: courses " << chart.rows - chart.bindOffRows << '-' << chart.rows - 1
        << (bodyOnly ? " (left out)" : "") << '\n';
  out << knitout::chartText(chart, bodyOnly);
  return out.str();
}

std::string knitoutProgramText(const std::string& pattern, const std::string& chartPath,
                               const std::string& colorworkPath, int courses, int wales,
                               bool bindOff, bool hook, const std::string& carrier, double gauge,
                               const std::string& jacquard) {
  const StitchChart chart = !chartPath.empty()
                                ? loadChartFile(chartPath)
                                : builtinPattern(pattern.empty() ? "jersey" : pattern);
  knitout::WriterOptions options;
  options.courses = courses;
  options.wales = wales;
  options.bindOff = bindOff;
  options.hook = hook;
  options.carrier = carrier;
  options.gauge = gauge;
  if (jacquard == "birdseye") options.jacquard = knitout::Jacquard::Birdseye;
  if (jacquard == "ladder") options.jacquard = knitout::Jacquard::Ladder;
  ColorChart colors;
  if (!colorworkPath.empty()) {
    colors = loadColorChart(colorworkPath);
    const int count = colors.palette.empty()
                          ? *std::max_element(colors.cells.begin(), colors.cells.end()) + 1
                          : static_cast<int>(colors.palette.size());
    checkColorChart(colors, count);
    options.colorwork = &colors;
    options.carriers = knitout::writerCarriers(carrier, count);
  }
  std::ostringstream out;
  knitout::writeKnitout(out, chart, options);
  return out.str();
}

}  // namespace knitsim::cli
