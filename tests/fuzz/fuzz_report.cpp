// libFuzzer target for the writers of a plan's result: a PlanResult and an SvgScene built from
// the bytes (any numbers, NaN and infinities included; any strings, invalid UTF-8 and markup
// included; joint vectors of any length) go through io::to_json and io::to_svg. The JSON must be
// valid RFC 8259 JSON (checked by the strict validator below, independent of the writer) and the
// SVG well-formed XML as far as tags, attribute quotes and character data go, with no NaN or
// infinity among its coordinates; anything else is
// a finding, as are crashes and undefined behaviour (a NaN cast to int, for one).
#include <fuzzer/FuzzedDataProvider.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <trigrasp/report/json.hpp>
#include <trigrasp/report/svg.hpp>
#include <vector>

namespace {

[[noreturn]] void finding(const char* what, std::string_view text, std::size_t at) {
  const std::size_t from = at > 60 ? at - 60 : 0;
  std::fprintf(stderr, "%s at byte %zu: ...%.*s...\n", what, at,
               static_cast<int>(std::min<std::size_t>(120, text.size() - from)), text.data() + from);
  std::abort();
}

// A strict JSON validator (RFC 8259): one value, whitespace around it, UTF-8 strings.
class JsonValidator {
 public:
  explicit JsonValidator(std::string_view text) : s_(text) {}
  void check() {
    value(0);
    space();
    if (i_ != s_.size()) finding("JSON: text after the value", s_, i_);
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
  [[noreturn]] void fail(const char* what) const { finding(what, s_, i_); }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  void literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) fail("JSON: bad literal");
    i_ += word.size();
  }
  void value(int depth) {
    if (depth > 64) fail("JSON: nested too deep");
    space();
    const char c = peek();
    if (c == '{') {
      return sequence('}', "JSON: ',' or '}' expected", [&] {
        space();
        string();
        space();
        if (peek() != ':') fail("JSON: ':' expected");
        ++i_;
        value(depth + 1);
      });
    }
    if (c == '[') return sequence(']', "JSON: ',' or ']' expected", [&] { value(depth + 1); });
    if (c == '"') return string();
    if (c == 't') return literal("true");
    if (c == 'f') return literal("false");
    if (c == 'n') return literal("null");
    number();
  }
  // An object's members or an array's elements: after the opening bracket, `element` repeated
  // with commas between, up to `close`; empty allowed.
  template <class Element>
  void sequence(char close, const char* expected, Element&& element) {
    ++i_;
    space();
    if (peek() == close) {
      ++i_;
      return;
    }
    for (;;) {
      element();
      space();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      if (peek() != close) fail(expected);
      ++i_;
      return;
    }
  }
  void digits() {
    if (!(peek() >= '0' && peek() <= '9')) fail("JSON: digit expected");
    while (peek() >= '0' && peek() <= '9') ++i_;
  }
  void number() {
    if (peek() == '-') ++i_;
    if (peek() == '0')
      ++i_;
    else
      digits();
    if (peek() == '.') {
      ++i_;
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      ++i_;
      if (peek() == '+' || peek() == '-') ++i_;
      digits();
    }
  }
  void string() {
    if (peek() != '"') fail("JSON: string expected");
    ++i_;
    for (;;) {
      if (i_ >= s_.size()) fail("JSON: unterminated string");
      const auto c = static_cast<unsigned char>(s_[i_]);
      if (c == '"') {
        ++i_;
        return;
      }
      if (c < 0x20) fail("JSON: control character in a string");
      if (c == '\\') {
        ++i_;
        const char e = peek();
        if (e == 'u') {
          for (int k = 1; k <= 4; ++k) {
            if (i_ + k >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[i_ + k])))
              fail("JSON: bad \\u escape");
          }
          i_ += 5;
        } else if (std::string_view("\"\\/bfnrt").find(e) != std::string_view::npos && e != '\0') {
          ++i_;
        } else {
          fail("JSON: bad escape");
        }
        continue;
      }
      utf8_character();
    }
  }
  // One UTF-8 encoded character (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
  void utf8_character() {
    const auto b0 = static_cast<unsigned char>(s_[i_]);
    if (b0 < 0x80) {
      ++i_;
      return;
    }
    int extra = 0;
    unsigned lo = 0x80, hi = 0xBF;
    if (b0 >= 0xC2 && b0 <= 0xDF)
      extra = 1;
    else if (b0 >= 0xE0 && b0 <= 0xEF) {
      extra = 2;
      if (b0 == 0xE0) lo = 0xA0;
      if (b0 == 0xED) hi = 0x9F;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
      extra = 3;
      if (b0 == 0xF0) lo = 0x90;
      if (b0 == 0xF4) hi = 0x8F;
    } else {
      fail("JSON: invalid UTF-8 in a string");
    }
    for (int k = 1; k <= extra; ++k) {
      if (i_ + k >= s_.size()) fail("JSON: truncated UTF-8 in a string");
      const auto b = static_cast<unsigned char>(s_[i_ + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) fail("JSON: invalid UTF-8 in a string");
    }
    i_ += static_cast<std::size_t>(extra) + 1;
  }
};

// XML well-formedness as far as an SVG writer can break it: tags nest and close, attribute
// values are quoted and hold no '<', character data and attributes hold '&' only in entities.
void check_xml(std::string_view s) {
  std::vector<std::string_view> open;
  std::size_t i = 0;
  const auto entity = [&](std::size_t at) {
    const std::size_t semi = s.find(';', at);
    if (semi == std::string_view::npos || semi - at > 8) finding("SVG: bare '&'", s, at);
    const std::string_view name = s.substr(at + 1, semi - at - 1);
    if (!(name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos" ||
          (!name.empty() && name[0] == '#')))
      finding("SVG: unknown entity", s, at);
    return semi + 1;
  };
  while (i < s.size()) {
    if (s[i] == '&') {
      i = entity(i);
      continue;
    }
    if (s[i] == '>') finding("SVG: '>' outside a tag", s, i);  // legal XML, but never written on purpose
    if (s[i] != '<') {
      ++i;
      continue;
    }
    const bool closing = i + 1 < s.size() && s[i + 1] == '/';
    std::size_t j = i + (closing ? 2 : 1);
    const std::size_t name_start = j;
    while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-' || s[j] == ':')) ++j;
    if (j == name_start) finding("SVG: '<' not starting a tag", s, i);
    const std::string_view name = s.substr(name_start, j - name_start);
    // Attributes: name='value' or name="value".
    for (;;) {
      while (j < s.size() && (s[j] == ' ' || s[j] == '\n' || s[j] == '\t')) ++j;
      if (j >= s.size()) finding("SVG: unterminated tag", s, i);
      if (s[j] == '>' || (s[j] == '/' && j + 1 < s.size() && s[j + 1] == '>')) break;
      const std::size_t attr = j;
      while (j < s.size() &&
             (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-' || s[j] == ':' || s[j] == '_'))
        ++j;
      if (j == attr || j + 1 >= s.size() || s[j] != '=' || (s[j + 1] != '\'' && s[j + 1] != '"'))
        finding("SVG: bad attribute", s, attr);
      const char quote = s[j + 1];
      j += 2;
      const std::size_t value_start = j;
      while (j < s.size() && s[j] != quote) {
        if (s[j] == '<') finding("SVG: '<' in an attribute", s, j);
        if (s[j] == '&')
          j = entity(j);
        else
          ++j;
      }
      if (j >= s.size()) finding("SVG: unterminated attribute", s, attr);
      const std::string_view value = s.substr(value_start, j - value_start);
      if (value.find("nan") != std::string_view::npos || value.find("inf") != std::string_view::npos)
        finding("SVG: a coordinate that is not a number", s, value_start);
      ++j;
    }
    const bool self_closing = s[j] == '/';
    i = j + (self_closing ? 2 : 1);
    if (closing) {
      if (open.empty() || open.back() != name) finding("SVG: closing tag does not match", s, name_start);
      open.pop_back();
    } else if (!self_closing) {
      open.push_back(name);
    }
  }
  if (!open.empty()) finding("SVG: unclosed tag", s, s.size());
}

double any_double(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return std::numeric_limits<double>::max();
    case 4:
      return in.ConsumeFloatingPoint<double>();
    default:
      return in.ConsumeFloatingPointInRange<double>(-2.0, 2.0);
  }
}

Eigen::Vector3d any_vector(FuzzedDataProvider& in) { return {any_double(in), any_double(in), any_double(in)}; }

Eigen::VectorXd any_joints(FuzzedDataProvider& in) {
  Eigen::VectorXd v(in.ConsumeIntegralInRange<int>(0, 12));
  for (auto& x : v) x = any_double(in);
  return v;
}

trigrasp::PlacedCapsule any_capsule(FuzzedDataProvider& in) {
  trigrasp::PlacedCapsule c;
  c.part = in.ConsumeRandomLengthString(20);
  c.a = any_vector(in);
  c.b = any_vector(in);
  c.radius = any_double(in);
  c.depth = any_double(in);
  return c;
}

trigrasp::Grasp any_grasp(FuzzedDataProvider& in) {
  trigrasp::Grasp g;
  for (std::size_t f = 0; f < 3; ++f) {
    g.contacts[f].position = any_vector(in);
    g.contacts[f].normal = any_vector(in);
    g.cloud_indices[f] = in.ConsumeIntegral<std::size_t>();
    g.hidden[f] = in.ConsumeBool();
    g.on_edge[f] = in.ConsumeBool();
    g.pad_positions[f] = any_vector(in);
    g.position_error[f] = any_double(in);
    g.force_normal_angle[f] = any_double(in);
    g.contact_of_finger[f] = in.ConsumeIntegral<int>();
  }
  g.desired_shape = in.ConsumeIntegral<int>();
  g.shape = in.ConsumeIntegral<int>();
  g.near_top = in.ConsumeBool();
  g.size_cost = any_double(in);
  g.shape_cost = any_double(in);
  g.search_cost = any_double(in);
  g.force_closure_margin = any_double(in);
  g.robust = in.ConsumeBool();
  if (in.ConsumeBool()) g.quality = any_double(in);
  g.manipulator_label = in.ConsumeRandomLengthString(40);
  g.hand_name = in.ConsumeRandomLengthString(40);
  g.arm_name = in.ConsumeRandomLengthString(40);
  Eigen::Matrix3d linear;
  for (int r = 0; r < 3; ++r) linear.row(r) = any_vector(in).transpose();
  if (in.ConsumeBool())
    linear = Eigen::Quaterniond(any_double(in), any_double(in), any_double(in), any_double(in))
                 .normalized()
                 .toRotationMatrix();
  g.palm_in_root.linear() = linear;
  g.palm_in_root.translation() = any_vector(in);
  g.hand_joints = any_joints(in);
  g.hand_kinematic_joints = any_joints(in);
  g.hand_ik_cost = any_double(in);
  g.hand_ik_success = in.ConsumeBool();
  g.hand_ik_reason = in.ConsumeRandomLengthString(60);
  g.arm_joints = any_joints(in);
  g.reachable = in.ConsumeBool();
  g.arm_position_error = any_double(in);
  g.arm_orientation_error = any_double(in);
  g.manipulability = any_double(in);
  g.arm_reason = in.ConsumeRandomLengthString(60);
  g.intrusion = any_double(in);
  g.clear = in.ConsumeBool();
  g.clear_required = in.ConsumeBool();
  for (int k = in.ConsumeIntegralInRange<int>(0, 3); k > 0; --k) g.hand_joint_names.push_back(in.ConsumeRandomLengthString(20));
  for (int k = in.ConsumeIntegralInRange<int>(0, 3); k > 0; --k) g.arm_joint_names.push_back(in.ConsumeRandomLengthString(20));
  g.pad_radius = any_double(in);
  g.pad_standoff = any_double(in);
  g.reached_palm_in_root.translation() = any_vector(in);
  for (int k = in.ConsumeIntegralInRange<int>(0, 4); k > 0; --k) g.hand_capsules.push_back(any_capsule(in));
  g.pre_grasp.planned = in.ConsumeBool();
  g.pre_grasp.palm_in_root.translation() = any_vector(in);
  g.pre_grasp.approach_direction = any_vector(in);
  g.pre_grasp.hand_joints = any_joints(in);
  g.pre_grasp.arm_joints = any_joints(in);
  g.pre_grasp.path_depth = any_double(in);
  g.pre_grasp.clear = in.ConsumeBool();
  g.pre_grasp.reason = in.ConsumeRandomLengthString(60);
  for (int k = in.ConsumeIntegralInRange<int>(0, 2); k > 0; --k) g.pre_grasp.hand_capsules.push_back(any_capsule(in));
  return g;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  trigrasp::PlanResult result;
  result.reason = in.ConsumeRandomLengthString(80);
  result.frame = in.ConsumeRandomLengthString(20);
  result.failed_stage = static_cast<trigrasp::PlanStage>(in.ConsumeIntegralInRange<int>(0, 7));
  result.deadline_hit = in.ConsumeBool();
  result.cloud_points = in.ConsumeIntegral<std::size_t>();
  result.thinning_step = in.ConsumeIntegral<std::size_t>();
  result.finite_points = in.ConsumeIntegral<std::size_t>();
  result.sampled_points = in.ConsumeIntegral<std::size_t>();
  result.contacts = in.ConsumeIntegral<std::size_t>();
  result.pad_misfits = in.ConsumeIntegral<std::size_t>();
  result.table_misfits = in.ConsumeIntegral<std::size_t>();
  result.edge_points = in.ConsumeIntegral<std::size_t>();
  result.seconds = {any_double(in), any_double(in), any_double(in), any_double(in), any_double(in), any_double(in)};
  const int grasps = in.ConsumeIntegralInRange<int>(0, 3);
  for (int k = 0; k < grasps; ++k) result.grasps.push_back(any_grasp(in));

  JsonValidator(trigrasp::io::to_json(result)).check();

  trigrasp::io::SvgScene scene;
  for (int k = in.ConsumeIntegralInRange<int>(0, 20); k > 0; --k) scene.cloud.push_back(any_vector(in));
  for (int k = in.ConsumeIntegralInRange<int>(0, 6); k > 0; --k) scene.sampled.push_back(any_vector(in));
  if (!result.grasps.empty()) scene.grasp = result.grasps.front();
  for (int k = in.ConsumeIntegralInRange<int>(0, 4); k > 0; --k) {
    scene.hand.push_back(any_capsule(in));
  }
  scene.mu = any_double(in);
  scene.title = in.ConsumeRandomLengthString(80);
  check_xml(trigrasp::io::to_svg(scene, in.ConsumeIntegralInRange<int>(40, 800)));
  return 0;
}
