#include "knitsim/spec/spec.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "knitsim/errors.hpp"
#include "knitsim/io/io.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/spec/yarn_count.hpp"
#include "stitch_keys.hpp"
#include "yarn_keys.hpp"

namespace knitsim {

namespace {

using nlohmann::json;

constexpr std::array kKeys = {
    SpecKey{"loop_width", "--loop-width", "-W", SpecValueKind::Length,
            "loop width W in mm: wale spacing"},
    SpecKey{"loop_height", "--loop-height", "-H", SpecValueKind::Length,
            "loop height H in mm: sinker base to needle-loop head"},
    SpecKey{"yarn_diameter", "--yarn-diameter", "-d", SpecValueKind::Length,
            "yarn diameter d in mm"},
    SpecKey{"course_spacing", "--course-spacing", "-C", SpecValueKind::Length,
            "course spacing C in mm: y offset between courses"},
    SpecKey{"thickness", "--thickness", "-T", SpecValueKind::Length,
            "thickness T in mm: amplitude of the centreline's z excursion"},
    SpecKey{"courses", "--courses", "-m", SpecValueKind::Count, "number of courses m (rows)"},
    SpecKey{"wales", "--wales", "-n", SpecValueKind::Count, "number of wales n (columns)"},
    SpecKey{"origin", "--origin", "", SpecValueKind::Point,
            "X,Y,Z of P0 of the first loop, in mm"},
    SpecKey{"colors", "--colors", "", SpecValueKind::ColorList,
            "yarn colours cycled over courses, e.g. \"#c0392b,#ecf0f1\""},
    SpecKey{"yarn_diameters", "--yarn-diameters", "", SpecValueKind::LengthList,
            "yarn diameters in mm cycled over courses, e.g. 0.2,0.3"},
    SpecKey{"stitch_length", "--stitch-length", "-L", SpecValueKind::Length,
            "stitch length L in mm (yarn per loop): derives W, C from Munden's constants and H so "
            "the loop is L long; explicit -W, -C, -H win"},
    SpecKey{"relaxation_state", "--relaxation-state", "--state", SpecValueKind::Text,
            "dry-relaxed (the default), wet-relaxed or fully-relaxed: picks Munden's constants "
            "for --stitch-length"},
    SpecKey{"yarn_count", "--yarn-count", "", SpecValueKind::Text,
            "yarn count with its unit: 30Ne, 20tex, 150den (150D), 48Nm, 167dtex; plied as mills "
            "write it, 30/2Ne (count/plies) or 2/30Nm (plies/count, resultant 15Nm); gives d "
            "unless -d is given"},
    SpecKey{"yarn_tex", "--yarn-tex", "", SpecValueKind::Number,
            "yarn linear density in tex (g/km), the same as --yarn-count <N>tex"},
    SpecKey{"fibre_density", "--fibre-density", "", SpecValueKind::Number,
            "fibre density in g/cm³ for d from the count (default 1.54, cotton)"},
    SpecKey{"relax", "--relax", "", SpecValueKind::Flag,
            "relax the yarns: clear (a bare --relax, or true) moves the jersey loop's data points as "
            "little as possible until the yarns no longer interpenetrate, physical relaxes every "
            "yarn as an elastic rod (bending, contact, fixed length) and finds the fabric's width "
            "and course spacing; false: not at all"},
    SpecKey{"boundary", "--boundary", "", SpecValueKind::Text,
            "the physical relaxation's boundary: periodic (the repeat tiles the fabric, the "
            "default); free (the whole m × n fabric with free edges, which curl; 2 × 2 to 4096 "
            "loops, minutes past 8 × 8)"},
    // The stitch stage (stitch_keys.cpp parses these).
    SpecKey{"pattern", "--pattern", "", SpecValueKind::Text,
            "stitch pattern: jersey, reverse-jersey, rib-1x1, rib-2x2, garter, seed, single-pique, "
            "cross-miss (a spec file may give an array of chart rows instead)"},
    SpecKey{"chart", "--chart", "", SpecValueKind::Text,
            "stitch chart file: rows of K P T M, the last line course 0 (docs/patterns.md)"},
    SpecKey{"knitout", "--knitout", "", SpecValueKind::Text,
            "knitout program (.k) whose fabric (one layer, or two: tubes, interlock) is the pattern; "
            "sets the courses, wales and, from ;;Gauge:, W unless given"},
    SpecKey{"colorwork", "--colorwork", "", SpecValueKind::Text,
            "colour chart, FILE.png (one pixel per stitch) or FILE.txt (digits indexing --colors)"},
    SpecKey{"max_float", "--max-float", "", SpecValueKind::Count,
            "longest float in needles before a warning (default 5)"},
    // Fabric engineering: the machine and the fibre (knitsim/machine/knitting_machine.hpp).
    SpecKey{"machine", "--machine", "", SpecValueKind::Text, "circular or flat"},
    SpecKey{"gauge", "--gauge", "", SpecValueKind::Number, "machine gauge: needles per inch, 3 to 60"},
    SpecKey{"machine_diameter", "--machine-diameter", "", SpecValueKind::Number,
            "cylinder diameter in inches, 5 to 60 (circular machines)"},
    SpecKey{"needles", "--needles", "", SpecValueKind::Number,
            "needles in work: required on a flat bed; circular default round(pi * diameter * gauge)"},
    SpecKey{"feeders", "--feeders", "", SpecValueKind::Number,
            "feeders (knitting systems), a positive whole number: courses per revolution"},
    SpecKey{"rpm", "--rpm", "", SpecValueKind::Number,
            "machine speed in revolutions (flat bed: carriage traverses) per minute"},
    SpecKey{"efficiency", "--efficiency", "", SpecValueKind::Number,
            "fraction of the time the machine runs, 0 to 1"},
    SpecKey{"fibre", "--fibre", "", SpecValueKind::Text,
            "fibre preset: cotton, polyester, viscose, wool, acrylic, elastane, cotton/elastane[:P]; "
            "sets fibre_density and the moisture regain"},
    // The yarn's structure, for drawing it (yarn_keys.cpp parses these; knitsim/spec/yarn_structure.hpp).
    SpecKey{"yarn_preset", "--yarn-preset", "", SpecValueKind::Text,
            "yarn type: ring-cotton, open-end-cotton, worsted-wool, acrylic, polyester-filament; "
            "sets plies, twist factor and direction, fibre fineness, hairiness and fibre_density"},
    SpecKey{"plies", "--plies", "", SpecValueKind::Count,
            "plies twisted together, 1 to 6 (default: the yarn count's, 2/30Nm has 2, else 1)"},
    SpecKey{"twist", "--twist", "", SpecValueKind::Number,
            "turns per metre of the twist that shows outside (ply twist of a plied yarn); default "
            "from the count: metric twist factor times sqrt(Nm)"},
    SpecKey{"twist_direction", "--twist-direction", "", SpecValueKind::Text,
            "S or Z (ISO 2); default Z for a single, S for a plied yarn"},
    SpecKey{"fibres", "--fibres", "", SpecValueKind::Count,
            "fibres per ply (default: ply tex / fibre tex)"},
    SpecKey{"hairiness", "--hairiness", "", SpecValueKind::Number,
            "protruding fibres per mm of yarn, 0 or more"},
    SpecKey{"hair_length", "--hair-length", "", SpecValueKind::Length,
            "mean length of the protruding fibres in mm, 0 or more"},
};

constexpr std::array kAliases = {
    SpecOptionAlias{"colors", "--colours"},
    SpecOptionAlias{"fibre_density", "--fiber-density"},
};

std::string inQuotes(std::string_view s) { return quoteInput(s); }

// A JSON value for a message: scalars as JSON, arrays and objects up to a few levels and a few
// hundred characters, so a huge or deeply nested value costs neither time nor stack.
void appendExcerpt(std::string& out, const nlohmann::json& v, int depth, size_t budget) {
  if (out.size() >= budget) return;
  if (v.is_array() || v.is_object()) {
    const bool array = v.is_array();
    out += array ? '[' : '{';
    if (depth >= 4) {
      out += "...";
    } else {
      bool first = true;
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (out.size() >= budget) break;
        if (!first) out += ", ";
        first = false;
        if (!array) out += nlohmann::json(it.key()).dump(-1, ' ', true, nlohmann::json::error_handler_t::replace) + ": ";
        appendExcerpt(out, *it, depth + 1, budget);
      }
    }
    out += array ? ']' : '}';
    return;
  }
  out += v.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
}

std::string excerpt(const nlohmann::json& v) {
  std::string out;
  appendExcerpt(out, v, 0, kMaxQuotedInput);
  if (out.size() > kMaxQuotedInput) out = out.substr(0, kMaxQuotedInput) + "...";
  return out;
}

Rgb color(const std::string& field, const std::string& text) {
  // parseHexColor quotes the text as it is; say it again on one line.
  try {
    return parseHexColor(field, text);
  } catch (const InvalidParameterError&) {
    throw InvalidParameterError(field, "colour must be #rrggbb or #rgb in hexadecimal, got " +
                                           quoteInput(text));
  }
}

const SpecKey* findKey(std::string_view key) {
  for (const SpecKey& k : kKeys)
    if (k.key == key) return &k;
  return nullptr;
}

[[noreturn]] void unknownKey(std::string_view key) {
  std::string msg = "is not a spec key";
  const SpecKey* best = nullptr;
  size_t bestDistance = 3;  // suggest only close matches
  for (const SpecKey& k : kKeys) {
    if (key.size() > 64) break;  // the distance is quadratic in the length
    const size_t dist = editDistance(key, k.key);
    if (dist < bestDistance) {
      bestDistance = dist;
      best = &k;
    }
  }
  if (best) msg += " (did you mean '" + std::string(best->key) + "'?)";
  msg += "; allowed keys:";
  for (const SpecKey& k : kKeys) msg += " " + std::string(k.key);
  throw InvalidParameterError(escapeInput(key, 64), msg);
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) items.push_back(trim(item));
  if (!text.empty() && text.back() == ',') items.emplace_back();
  return items;
}

double parseLength(std::string_view field, const std::string& text) {
  return parseLengthMm(field, text);
}

int parseCount(std::string_view field, const std::string& text) {
  const long v = parseWholeNumber(field, text);
  const long limit = field == "courses" ? kMaxCourses : kMaxWales;
  if (v < 1 || v > limit)
    throw InvalidParameterError(std::string(field), "must be a whole number from 1 to " +
                                                        std::to_string(limit) + ", got " + text);
  return static_cast<int>(v);
}

Vec3 parsePoint(std::string_view field, const std::string& text) {
  const auto items = splitList(text);
  if (items.size() != 3)
    throw InvalidParameterError(std::string(field),
                                "must be three finite numbers X,Y,Z in mm, got " + inQuotes(text));
  Vec3 p;
  for (int k = 0; k < 3; ++k) p[k] = parseLength(field, items[static_cast<size_t>(k)]);
  return p;
}

void setFromJson(FabricSpec& spec, const SpecKey& key, const json& value) {
  if (detail::setStitchKeyFromJson(spec, key.key, value)) return;
  if (detail::setYarnKeyFromJson(spec, key.key, value)) return;
  const std::string field(key.key);
  spec.explicitKeys.insert(field);
  const auto number = [&](const json& v, const char* what) {
    if (!v.is_number())
      throw InvalidParameterError(field, std::string("must be ") + what + ", got " + excerpt(v));
    return v.get<double>();
  };
  // A length is a JSON number in mm or a string with its unit ("2.8mm"); a number written as a
  // string ("1") is a mistake of type, as before.
  const auto length = [&](const json& v, const char* what) {
    if (v.is_string()) {
      const std::string text = v.get<std::string>();
      bool plainNumber = true;
      try {
        (void)parseFiniteNumber(field, text);
      } catch (const InvalidParameterError&) {
        plainNumber = false;
      }
      if (!plainNumber) return parseLength(field, text);
    }
    return number(v, what);
  };
  switch (key.kind) {
    case SpecValueKind::Length: {
      const double v = length(value, "a length in mm (a JSON number, or a string such as \"2.8mm\")");
      if (field == "loop_width") spec.loop.loopWidth = v;
      else if (field == "loop_height") spec.loop.loopHeight = v;
      else if (field == "yarn_diameter") spec.loop.yarnDiameter = v;
      else if (field == "course_spacing") spec.loop.courseSpacing = v;
      else if (field == "thickness") spec.loop.thickness = v;
      else if (field == "stitch_length") spec.stitchLength = v;
      return;
    }
    case SpecValueKind::Number: {
      const double v = number(value, "a number (a JSON number)");
      if (field == "yarn_tex") spec.yarnCount = YarnCount{v, CountSystem::Tex};
      else if (field == "fibre_density") spec.fibreDensity = v;
      else if (field == "gauge") spec.machine.gauge = v;  // machine keys: ranges in validate()
      else if (field == "machine_diameter") spec.machine.diameter = v;
      else if (field == "needles") spec.machine.needles = v;
      else if (field == "feeders") spec.machine.feeders = v;
      else if (field == "rpm") spec.machine.rpm = v;
      else if (field == "efficiency") spec.machine.efficiency = v;
      return;
    }
    case SpecValueKind::Text: {
      if (!value.is_string())
        throw InvalidParameterError(field, "must be a string, got " + excerpt(value));
      setSpecField(spec, key.key, value.get<std::string>());
      return;
    }
    case SpecValueKind::Flag: {
      // A spec file says true, false, "clear" or "physical" (the command line's yes/no/on/off
      // spellings are for typing, not for files).
      if (value.is_string() && (value.get<std::string>() == "clear" || value.get<std::string>() == "physical")) {
        setSpecField(spec, key.key, value.get<std::string>());
        return;
      }
      if (!value.is_boolean())
        throw InvalidParameterError(field, "must be true, false, \"clear\" or \"physical\", got " +
                                               excerpt(value));
      spec.relax = value.get<bool>();
      spec.relaxMode = RelaxMode::Clear;
      return;
    }
    case SpecValueKind::Count: {
      const long limit = field == "courses" ? kMaxCourses : kMaxWales;
      const std::string allowed = "a whole number from 1 to " + std::to_string(limit);
      const double v = number(value, allowed.c_str());
      if (v != std::floor(v) || v < 1 || v > static_cast<double>(limit))
        throw InvalidParameterError(field, "must be " + allowed + ", got " + excerpt(value));
      (field == "courses" ? spec.courses : spec.wales) = static_cast<int>(v);
      return;
    }
    case SpecValueKind::Point: {
      if (!value.is_array() || value.size() != 3)
        throw InvalidParameterError(field, "must be an array of three numbers [x, y, z] in mm, got " +
                                               excerpt(value));
      for (size_t k = 0; k < 3; ++k)
        spec.origin[static_cast<Eigen::Index>(k)] =
            length(value[k], "an array of three numbers [x, y, z] in mm");
      return;
    }
    case SpecValueKind::ColorList: {
      std::vector<Rgb> colors;
      if (value.is_string()) {
        setSpecField(spec, key.key, value.get<std::string>());
        return;
      }
      if (!value.is_array() || value.empty())
        throw InvalidParameterError(field, "must be a non-empty array of \"#rrggbb\" strings, got " +
                                               excerpt(value));
      for (const json& c : value) {
        if (!c.is_string())
          throw InvalidParameterError(field, "must be an array of \"#rrggbb\" strings, got " +
                                                 excerpt(c));
        colors.push_back(color(field, c.get<std::string>()));
      }
      spec.courseColors = std::move(colors);
      return;
    }
    case SpecValueKind::LengthList: {
      if (!value.is_array() || value.empty())
        throw InvalidParameterError(field, "must be a non-empty array of lengths in mm, got " +
                                               excerpt(value));
      std::vector<double> lengths;
      for (const json& v : value) lengths.push_back(length(v, "an array of lengths in mm"));
      spec.courseYarnDiameters = std::move(lengths);
      return;
    }
  }
}

}  // namespace

std::span<const SpecKey> specKeys() { return kKeys; }

std::span<const SpecOptionAlias> specOptionAliases() { return kAliases; }

size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1);
  std::vector<size_t> cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}


namespace {

// Length of the UTF-8 sequence starting at s[i], or 0 when it is not a valid one (overlong forms,
// surrogates and code points past U+10FFFF included).
size_t utf8Length(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  size_t n = 0;
  unsigned long cp = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) { n = 2; cp = c & 0x1FU; }
  else if (c >= 0xE0 && c <= 0xEF) { n = 3; cp = c & 0x0FU; }
  else if (c >= 0xF0 && c <= 0xF4) { n = 4; cp = c & 0x07U; }
  else return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0U) != 0x80U) return 0;
    cp = (cp << 6U) | (byte(i + k) & 0x3FU);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000) || cp > 0x10FFFF ||
      (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return n;
}

// Escapes `text` into one printable line; returns how many input bytes were taken (all, or as
// many as fit in maxBytes of input). With a quote character, backslashes and that quote are
// escaped too, so the quoted text reads back unambiguously; without, text that is already escaped
// passes through unchanged.
size_t appendEscaped(std::string& out, std::string_view text, size_t maxBytes, char quote) {
  size_t i = 0;
  while (i < text.size() && i < maxBytes) {
    const char c = text[i];
    const size_t n = utf8Length(text, i);
    if (n > 1) {
      if (i + n > maxBytes) break;
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    const auto u = static_cast<unsigned char>(c);
    if (n == 0 || u < 0x20 || u == 0x7F) {
      switch (c) {
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default: {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\x";
          out += kHex[u >> 4U];
          out += kHex[u & 0xFU];
        }
      }
    } else if (quote != 0 && (c == '\\' || c == quote)) {
      out += '\\';
      out += c;
    } else {
      out += c;
    }
    ++i;
  }
  return i;
}

}  // namespace

std::string quoteInput(std::string_view text, size_t maxBytes) {
  std::string out = "'";
  const size_t taken = appendEscaped(out, text, maxBytes, '\'');
  if (taken < text.size()) out += "...";
  out += '\'';
  if (taken < text.size()) out += " (" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::string escapeInput(std::string_view text, size_t maxBytes) {
  std::string out;
  if (appendEscaped(out, text, maxBytes, 0) < text.size()) out += "...";
  return out;
}

double parseLengthMm(std::string_view field, const std::string& text) {
  const std::string t = trim(text);
  const char* first = t.data();
  const char* last = t.data() + t.size();
  if (!t.empty() && *first == '+') ++first;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(first, last, v);
  const auto bad = [&] {
    return InvalidParameterError(std::string(field),
                                 "must be a finite length: a number in mm, or with a unit "
                                 "(2.8mm, 0.28cm, 280um), got " + quoteInput(text));
  };
  if (t.empty() || ec != std::errc() || !std::isfinite(v)) throw bad();
  std::string unit(end, last);
  unit = trim(unit);
  double scale = 1.0;
  if (unit.empty() || unit == "mm") scale = 1.0;
  else if (unit == "cm") scale = 10.0;
  else if (unit == "m") scale = 1000.0;
  else if (unit == "um" || unit == "\u00b5m" || unit == "\u03bcm") scale = 1e-3;
  else throw bad();
  const double mm = v * scale;
  if (!std::isfinite(mm)) throw bad();
  return mm;
}

double parseFiniteNumber(std::string_view field, const std::string& text) {
  const std::string t = trim(text);
  double v = 0.0;
  const char* first = t.data();
  const char* last = t.data() + t.size();
  if (!t.empty() && *first == '+') ++first;  // from_chars rejects a leading plus
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (t.empty() || ec != std::errc() || ptr != last || !std::isfinite(v))
    throw InvalidParameterError(std::string(field), "must be a finite number, got " + inQuotes(text));
  return v;
}

long parseWholeNumber(std::string_view field, const std::string& text) {
  const std::string t = trim(text);
  long v = 0;
  const char* first = t.data();
  const char* last = t.data() + t.size();
  if (!t.empty() && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (t.empty() || ec != std::errc() || ptr != last)
    throw InvalidParameterError(std::string(field), "must be a whole number, got " + inQuotes(text));
  return v;
}

void setSpecField(FabricSpec& spec, std::string_view keyName, const std::string& text) {
  const SpecKey* key = findKey(keyName);
  if (!key) unknownKey(keyName);
  if (detail::setStitchKeyFromText(spec, key->key, text)) return;
  if (detail::setYarnKeyFromText(spec, key->key, text)) return;
  const std::string field(key->key);
  spec.explicitKeys.insert(field);
  switch (key->kind) {
    case SpecValueKind::Length: {
      const json v = parseLength(field, text);
      setFromJson(spec, *key, v);
      return;
    }
    case SpecValueKind::Number: {
      const json v = parseFiniteNumber(field, text);
      setFromJson(spec, *key, v);
      return;
    }
    case SpecValueKind::Text: {
      if (field == "relaxation_state") spec.relaxationState = parseRelaxationState(text);
      else if (field == "yarn_count") spec.yarnCount = parseYarnCount(text);
      else if (field == "machine") spec.machine.type = parseMachineType(text);
      else if (field == "boundary") {
        if (trim(text) == "periodic") spec.relaxBoundary = RelaxBoundary::Periodic;
        else if (trim(text) == "free") spec.relaxBoundary = RelaxBoundary::Free;
        else
          throw InvalidParameterError(field, "must be periodic or free, got " + inQuotes(text));
      }
      else if (field == "fibre") {
        spec.fibre = parseFibre(text);
        if (!spec.explicitKeys.contains("fibre_density")) spec.fibreDensity = spec.fibre->density;
      }
      return;
    }
    case SpecValueKind::Count: {
      const int v = parseCount(field, text);
      (field == "courses" ? spec.courses : spec.wales) = v;
      return;
    }
    case SpecValueKind::Flag: {
      std::string t = trim(text);
      std::transform(t.begin(), t.end(), t.begin(),
                     [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
      if (t == "true" || t == "1" || t == "yes" || t == "on" || t == "clear") {
        spec.relax = true;
        spec.relaxMode = RelaxMode::Clear;
      } else if (t == "physical") {
        spec.relax = true;
        spec.relaxMode = RelaxMode::Physical;
      } else if (t == "false" || t == "0" || t == "no" || t == "off") {
        spec.relax = false;
        spec.relaxMode = RelaxMode::Clear;
      } else {
        throw InvalidParameterError(field, "must be clear, physical, true (clear) or false, got " +
                                               inQuotes(text));
      }
      return;
    }
    case SpecValueKind::Point: spec.origin = parsePoint(field, text); return;
    case SpecValueKind::ColorList: {
      std::vector<Rgb> colors;
      for (const std::string& item : splitList(text)) colors.push_back(color(field, item));
      if (colors.empty())
        throw InvalidParameterError(field, "must list at least one colour, e.g. \"#c0392b,#ecf0f1\"");
      spec.courseColors = std::move(colors);
      return;
    }
    case SpecValueKind::LengthList: {
      std::vector<double> lengths;
      for (const std::string& item : splitList(text)) lengths.push_back(parseLength(field, item));
      if (lengths.empty())
        throw InvalidParameterError(field, "must list at least one length in mm, e.g. 0.2,0.3");
      spec.courseYarnDiameters = std::move(lengths);
      return;
    }
  }
}

FabricSpec applySpecJson(const json& object, FabricSpec base) {
  if (!object.is_object())
    throw SpecFileError("a spec must be a JSON object of settings, got a JSON " +
                        std::string(object.type_name()));
  for (const auto& [name, value] : object.items()) {
    const SpecKey* key = findKey(name);
    if (!key) unknownKey(name);
  }
  // Two keys for one yarn: which wins must not depend on the order keys are applied in.
  if (object.contains("yarn_count") && object.contains("yarn_tex"))
    throw InvalidParameterError(
        "yarn_count", "and yarn_tex both name the yarn: give one of them, yarn_count (\"20tex\") "
                      "or yarn_tex (20), got yarn_count " + excerpt(object["yarn_count"]) +
                      " and yarn_tex " + excerpt(object["yarn_tex"]));
  for (const auto& [name, value] : object.items()) setFromJson(base, *findKey(name), value);
  return base;
}

namespace {

// The deepest nesting of arrays and objects in JSON text, counted without parsing (strings are
// skipped), stopping as soon as it passes `limit`. Returns the depth and the line it was reached.
std::pair<int, long> nestingDepth(std::string_view text, int limit) {
  int depth = 0;
  int deepest = 0;
  long line = 1;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (inString) {
      if (c == '\\') ++i;
      else if (c == '"') inString = false;
      continue;
    }
    if (c == '"') inString = true;
    else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return {deepest, line};
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return {deepest, line};
}

std::string withoutExceptionId(const std::string& what) {
  const auto pos = what.find("] ");
  return pos == std::string::npos ? what : what.substr(pos + 2);
}

}  // namespace

FabricSpec parseSpecText(std::string_view text, const std::string& name, FabricSpec base) {
  const std::string where = "spec file " + quoteInput(name);
  // The parser does not recurse, but messages and copies of a value would: refuse deep nesting
  // before parsing.
  if (const auto [depth, line] = nestingDepth(text, kMaxSpecNesting); depth > kMaxSpecNesting)
    throw SpecFileError(where + " nests arrays or objects more than " +
                        std::to_string(kMaxSpecNesting) + " deep (line " + std::to_string(line) +
                        "); a spec's values are numbers, strings or short arrays");
  std::string key;  // the top-level key being read, for a number past the range of a double
  const json::parser_callback_t track = [&key](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth == 1 && parsed.is_string())
      key = parsed.get<std::string>();
    return true;
  };
  json object;
  try {
    object = json::parse(text.begin(), text.end(), track);
  } catch (const json::out_of_range& e) {
    // 406: "number overflow parsing '1e400'". That is a bad value of a key, not a broken file.
    std::string number = withoutExceptionId(e.what());
    if (const auto a = number.find('\''), b = number.rfind('\'');
        a != std::string::npos && b != std::string::npos && b > a)
      number = number.substr(a + 1, b - a - 1);
    throw InvalidParameterError(key.empty() ? "spec" : escapeInput(key, 64),
                                "must be a finite number, got " + quoteInput(number) +
                                    ", past the range of a double (about 1.8e308)");
  } catch (const json::exception& e) {
    throw SpecFileError(where + " is not valid JSON: " +
                        escapeInput(withoutExceptionId(e.what()), 2 * kMaxQuotedInput));
  }
  if (!object.is_object())
    throw SpecFileError(where + " must hold a JSON object of settings, not a JSON " +
                        std::string(object.type_name()));
  return applySpecJson(object, std::move(base));
}


namespace {

std::string fileKind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISDIR(mode)) return "a directory";
  return "not a regular file";
}

// Reads at most kMaxSpecFileBytes + 1 bytes, so input that never ends (a device) stops.
std::string readCapped(int fd, const std::string& where) {
  std::string text;
  char buffer[1 << 16];
  while (true) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw SpecFileError(where + " cannot be read: " + std::strerror(errno));
    }
    if (got == 0) break;
    text.append(buffer, static_cast<size_t>(got));
    if (text.size() > kMaxSpecFileBytes)
      throw SpecFileError(where + " is larger than the 16 MiB a spec file may hold");
  }
  return text;
}

}  // namespace

FabricSpec loadSpecFile(const std::filesystem::path& path, FabricSpec base) {
  const std::string name = path.string();
  const std::string where = "spec file " + quoteInput(name);
  if (name == "-" || name == "/dev/stdin")
    return parseSpecText(readCapped(STDIN_FILENO, "standard input"), "-", std::move(base));
  // stat() before open(): opening a FIFO for reading blocks until a writer comes.
  struct stat st {};
  if (::stat(name.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw SpecFileError(where + " does not exist");
    throw SpecFileError(where + " cannot be read: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw SpecFileError(where + " is a directory, not a JSON file");
  if (!S_ISREG(st.st_mode))
    throw SpecFileError(where + " is " + fileKind(st.st_mode) +
                        ", not a regular file; give a JSON file, or - for standard input");
  if (static_cast<unsigned long long>(st.st_size) > kMaxSpecFileBytes)
    throw SpecFileError(where + " is " + std::to_string(st.st_size) +
                        " bytes; a spec file may hold at most 16 MiB");
  // O_NONBLOCK: should the path have become a FIFO since stat(), open() still returns at once.
  const int fd = ::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw SpecFileError(where + " cannot be read: " + std::strerror(errno));
  std::string text;
  try {
    struct stat opened {};
    if (::fstat(fd, &opened) != 0 || !S_ISREG(opened.st_mode))
      throw SpecFileError(where + " is not a regular file");
    text = readCapped(fd, where);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return parseSpecText(text, name, std::move(base));
}

json specToJson(const FabricSpec& spec) {
  json j;
  // What resolveFabricSpec derives from the machine settings is left out unless it was given, so
  // the file says what the user said and a changed stitch length still takes effect.
  const auto derived = [&](std::string_view key, bool fromSettings) {
    return fromSettings && !spec.explicitKeys.contains(key);
  };
  const bool fromStitch = spec.stitchLength.has_value();
  if (!derived("loop_width", fromStitch)) j["loop_width"] = spec.loop.loopWidth;
  if (!derived("loop_height", fromStitch)) j["loop_height"] = spec.loop.loopHeight;
  // d follows from a count that was given; the default yarn's d is written out as it is, so the
  // file reads back to the same diameter.
  const bool countGivesDiameter = spec.yarnCount.has_value() &&
                                  (spec.explicitKeys.contains("yarn_count") ||
                                   spec.explicitKeys.contains("yarn_tex") ||
                                   spec.explicitKeys.contains("fibre_density"));
  if (!derived("yarn_diameter", countGivesDiameter)) j["yarn_diameter"] = spec.loop.yarnDiameter;
  if (!derived("course_spacing", fromStitch)) j["course_spacing"] = spec.loop.courseSpacing;
  if (spec.stitchLength) {
    j["stitch_length"] = *spec.stitchLength;
    j["relaxation_state"] = toString(spec.relaxationState);
  }
  if (spec.yarnCount) {
    j["yarn_count"] = toString(*spec.yarnCount);
    j["fibre_density"] = spec.fibreDensity;
  }
  j["thickness"] = spec.loop.thickness;
  j["courses"] = spec.courses;
  j["wales"] = spec.wales;
  j["origin"] = {spec.origin.x(), spec.origin.y(), spec.origin.z()};
  if (!spec.courseColors.empty()) {
    json colors = json::array();
    for (const Rgb& c : spec.courseColors) colors.push_back(toHex(c));
    j["colors"] = colors;
  }
  if (!spec.courseYarnDiameters.empty()) j["yarn_diameters"] = spec.courseYarnDiameters;
  if (spec.relax) j["relax"] = spec.relaxMode == RelaxMode::Physical ? json("physical") : json(true);
  if (spec.explicitKeys.contains("boundary"))
    j["boundary"] = spec.relaxBoundary == RelaxBoundary::Free ? "free" : "periodic";
  detail::stitchKeysToJson(spec, j);
  detail::yarnKeysToJson(spec, j);
  // Fabric engineering: the machine always, the fibre preset when one was chosen.
  j["machine"] = toString(spec.machine.type);
  j["gauge"] = spec.machine.gauge;
  j["machine_diameter"] = spec.machine.diameter;
  if (spec.machine.needles) j["needles"] = *spec.machine.needles;
  j["feeders"] = spec.machine.feeders;
  j["rpm"] = spec.machine.rpm;
  j["efficiency"] = spec.machine.efficiency;
  if (spec.fibre) j["fibre"] = spec.fibre->name;
  return j;
}

}  // namespace knitsim
