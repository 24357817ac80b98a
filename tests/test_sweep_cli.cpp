#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "knitsim/errors.hpp"
#include "sweep_options.hpp"
#include "test_support.hpp"

namespace knitsim {
namespace {

// Parses `args` into a subcommand carrying SweepCliOptions and resolves them.
SweepOptions resolveArgs(std::vector<std::string> args) {
  CLI::App app("test");
  CLI::App& command = *app.add_subcommand("sweep", "test");
  cli::SweepCliOptions options;
  options.addTo(command);
  args.insert(args.begin(), "sweep");
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);  // CLI11 takes a vector in reverse order
  return options.resolve();
}

std::string fieldOf(std::vector<std::string> args) {
  return test::fieldOf([&] { (void)resolveArgs(std::move(args)); });
}

TEST(SweepCliOptions, DefaultsAndValues) {
  const SweepOptions d = resolveArgs({});
  EXPECT_EQ(d.samplesPerLoop, SweepOptions{}.samplesPerLoop);
  EXPECT_EQ(d.sides, SweepOptions{}.sides);
  EXPECT_EQ(d.section.shape, CrossSectionShape::Circle);
  EXPECT_EQ(d.style, YarnStyle::Tube);
  const SweepOptions o = resolveArgs({"--samples-per-loop", "12", "--sides", "5", "--cross-section",
                                      "lenticular", "--aspect", "2.5", "--style", "spheres"});
  EXPECT_EQ(o.samplesPerLoop, 12);
  EXPECT_EQ(o.sides, 5);
  EXPECT_EQ(o.section.shape, CrossSectionShape::Lenticular);
  EXPECT_EQ(o.section.aspect, 2.5);
  EXPECT_EQ(o.style, YarnStyle::Spheres);
}

TEST(SweepCliOptions, OutOfRangeValuesNameTheirField) {
  EXPECT_EQ(fieldOf({"--samples-per-loop", "3"}), "samples_per_loop");
  EXPECT_EQ(fieldOf({"--samples-per-loop", "99999999999"}), "samples_per_loop");
  EXPECT_EQ(fieldOf({"--samples-per-loop", "1.5"}), "samples_per_loop");
  EXPECT_EQ(fieldOf({"--sides", "2"}), "sides");
  EXPECT_EQ(fieldOf({"--sides", ""}), "sides");
  EXPECT_EQ(fieldOf({"--cross-section", "oval"}), "cross_section");
  EXPECT_EQ(fieldOf({"--aspect", "0.5"}), "aspect");
  EXPECT_EQ(fieldOf({"--aspect", "nan"}), "aspect");
  EXPECT_EQ(fieldOf({"--aspect", "11"}), "aspect");
  EXPECT_EQ(fieldOf({"--style", "rope"}), "style");
}

}  // namespace
}  // namespace knitsim
