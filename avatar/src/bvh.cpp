#include "avatar/bvh.hpp"

#include <charconv>
#include <cmath>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

struct Token {
  std::string_view text;
  int line = 0;
};

// Splits the text into whitespace-separated tokens with their 1-based line numbers.
std::vector<Token> tokenize(std::string_view s, std::size_t end) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  while (i < end) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < end && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    out.push_back({s.substr(i, j - i), line});
    i = j;
  }
  return out;
}

std::string quote(std::string_view t) {
  std::string r(t.substr(0, 40));
  for (char& c : r)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return "'" + r + (t.size() > 40 ? "...'" : "'");
}

core::Status err(int line, const std::string& what) {
  return core::Status::parseError("line " + std::to_string(line) + ": " + what);
}

bool parseFloat(std::string_view t, float& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  double d = 0.0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), d);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(d)) return false;
  if (std::fabs(d) > 3.0e38) return false;
  out = static_cast<float>(d);
  return true;
}

bool parseInt(std::string_view t, long long& out) {
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool channelFromName(std::string_view t, BvhChannel& c) {
  static const std::pair<const char*, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [n, v] : kNames)
    if (t == n) {
      c = v;
      return true;
    }
  return false;
}

class HierarchyParser {
 public:
  HierarchyParser(const std::vector<Token>& t, const BvhLimits& limits, BvhMotion& out)
      : m_t(t), m_limits(limits), m_out(out) {}

  core::Status run() {
    if (m_t.empty()) return err(1, "empty file; expected HIERARCHY");
    if (m_t[0].text != "HIERARCHY")
      return err(m_t[0].line, "expected HIERARCHY, found " + quote(m_t[0].text));
    m_pos = 1;
    if (atEnd()) return err(lastLine(), "expected ROOT after HIERARCHY");
    if (peek().text != "ROOT")
      return err(peek().line, "expected ROOT, found " + quote(peek().text));
    ++m_pos;
    FIG_RETURN_IF_ERROR(joint(-1));
    if (!atEnd())
      return err(peek().line, "expected MOTION after the ROOT joint, found " + quote(peek().text) +
                                  " (only one ROOT is supported)");
    return core::Status::ok();
  }

 private:
  bool atEnd() const { return m_pos >= m_t.size(); }
  const Token& peek() const { return m_t[m_pos]; }
  int lastLine() const { return m_t.empty() ? 1 : m_t.back().line; }

  core::Status expect(std::string_view what) {
    if (atEnd()) return err(lastLine(), "unexpected end of HIERARCHY; expected '" + std::string(what) + "'");
    if (peek().text != what)
      return err(peek().line, "expected '" + std::string(what) + "', found " + quote(peek().text));
    ++m_pos;
    return core::Status::ok();
  }

  core::Status vec3(glm::vec3& v, const std::string& what) {
    for (int k = 0; k < 3; ++k) {
      if (atEnd()) return err(lastLine(), "unexpected end of HIERARCHY in " + what);
      if (!parseFloat(peek().text, v[k]))
        return err(peek().line, what + ": " + quote(peek().text) + " is not a finite number");
      ++m_pos;
    }
    return core::Status::ok();
  }

  // After ROOT/JOINT: name { OFFSET x y z CHANNELS n ... (JOINT ... | End Site {...})* }
  core::Status joint(int parent) {
    if (atEnd()) return err(lastLine(), "expected a joint name");
    const Token name = peek();
    if (name.text == "{") return err(name.line, "joint has no name before '{'");
    ++m_pos;
    if (static_cast<int>(m_out.joints.size()) >= m_limits.max_joints)
      return err(name.line, "more than " + std::to_string(m_limits.max_joints) + " joints");
    const std::string jname(name.text);
    if (!m_names.insert(jname).second)
      return err(name.line, "joint name " + quote(jname) + " is used twice");
    const int index = static_cast<int>(m_out.joints.size());
    m_out.joints.push_back({});
    m_out.joints[index].name = jname;
    m_out.joints[index].parent = parent;
    FIG_RETURN_IF_ERROR(expect("{"));
    FIG_RETURN_IF_ERROR(expect("OFFSET"));
    glm::vec3 off;
    FIG_RETURN_IF_ERROR(vec3(off, "OFFSET of joint " + quote(jname)));
    m_out.joints[index].offset = off;
    FIG_RETURN_IF_ERROR(expect("CHANNELS"));
    if (atEnd()) return err(lastLine(), "CHANNELS of joint " + quote(jname) + " has no count");
    long long count = 0;
    const Token ct = peek();
    if (!parseInt(ct.text, count))
      return err(ct.line, "CHANNELS count of joint " + quote(jname) + " = " + quote(ct.text) +
                              " is not an integer");
    if (count < 0 || count > 6)
      return err(ct.line, "CHANNELS count of joint " + quote(jname) + " = " +
                              std::to_string(count) + " must be between 0 and 6");
    ++m_pos;
    std::vector<BvhChannel> channels;
    for (long long k = 0; k < count; ++k) {
      BvhChannel c{};
      if (atEnd() || !channelFromName(peek().text, c))
        return err(atEnd() ? lastLine() : peek().line,
                   "CHANNELS of joint " + quote(jname) + " declares " + std::to_string(count) +
                       " channels but item " + std::to_string(k + 1) + " is " +
                       (atEnd() ? std::string("missing") : quote(peek().text)) +
                       ", not Xposition..Zrotation");
      for (BvhChannel e : channels)
        if (e == c)
          return err(peek().line, "CHANNELS of joint " + quote(jname) + " repeats " +
                                      bvhChannelName(c));
      channels.push_back(c);
      ++m_pos;
    }
    if (!atEnd()) {
      BvhChannel extra{};
      if (channelFromName(peek().text, extra))
        return err(peek().line, "CHANNELS of joint " + quote(jname) + " declares " +
                                    std::to_string(count) + " channels but lists more (" +
                                    quote(peek().text) + ")");
    }
    m_out.joints[index].channels = channels;
    m_out.joints[index].first_channel = m_out.channel_count;
    m_out.channel_count += static_cast<int>(count);
    while (true) {
      if (atEnd()) return err(lastLine(), "joint " + quote(jname) + ": missing '}'");
      const Token t = peek();
      if (t.text == "}") {
        ++m_pos;
        return core::Status::ok();
      }
      if (t.text == "JOINT") {
        ++m_pos;
        if (++m_depth > 256) return err(t.line, "joints nested deeper than 256");
        FIG_RETURN_IF_ERROR(joint(index));
        --m_depth;
        continue;
      }
      if (t.text == "End") {
        ++m_pos;
        FIG_RETURN_IF_ERROR(expect("Site"));
        FIG_RETURN_IF_ERROR(expect("{"));
        FIG_RETURN_IF_ERROR(expect("OFFSET"));
        glm::vec3 e;
        FIG_RETURN_IF_ERROR(vec3(e, "End Site OFFSET of joint " + quote(jname)));
        FIG_RETURN_IF_ERROR(expect("}"));
        if (m_out.joints[index].has_end_site)
          return err(t.line, "joint " + quote(jname) + " has two End Sites");
        m_out.joints[index].has_end_site = true;
        m_out.joints[index].end_site = e;
        continue;
      }
      if (t.text == "MOTION")
        return err(t.line, "MOTION before joint " + quote(jname) + " was closed with '}'");
      return err(t.line, "joint " + quote(jname) + ": expected JOINT, End Site or '}', found " +
                             quote(t.text));
    }
  }

  const std::vector<Token>& m_t;
  const BvhLimits& m_limits;
  BvhMotion& m_out;
  std::size_t m_pos = 0;
  int m_depth = 0;
  std::set<std::string> m_names;
};

// Finds "MOTION" as a whole token at the start of a line (after optional blanks).
std::size_t findMotion(std::string_view s) {
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t eol = s.find('\n', pos);
    if (eol == std::string_view::npos) eol = s.size();
    std::string_view line = s.substr(pos, eol - pos);
    const std::size_t a = line.find_first_not_of(" \t\r");
    if (a != std::string_view::npos) {
      line.remove_prefix(a);
      if (line.substr(0, 6) == "MOTION" &&
          (line.size() == 6 || std::isspace(static_cast<unsigned char>(line[6]))))
        return pos + a;
    }
    pos = eol + 1;
  }
  return std::string_view::npos;
}

}  // namespace

const char* bvhChannelName(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "?";
}

int BvhMotion::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

glm::quat BvhMotion::localRotation(int joint, int frame) const {
  const BvhJoint& j = joints[joint];
  glm::quat q(1, 0, 0, 0);
  for (std::size_t k = 0; k < j.channels.size(); ++k) {
    glm::vec3 axis;
    switch (j.channels[k]) {
      case BvhChannel::kXrotation: axis = {1, 0, 0}; break;
      case BvhChannel::kYrotation: axis = {0, 1, 0}; break;
      case BvhChannel::kZrotation: axis = {0, 0, 1}; break;
      default: continue;
    }
    const float deg = value(frame, j.first_channel + static_cast<int>(k));
    q = q * glm::angleAxis(glm::radians(deg), axis);
  }
  return glm::normalize(q);
}

glm::vec3 BvhMotion::localTranslation(int joint, int frame) const {
  const BvhJoint& j = joints[joint];
  glm::vec3 t = j.offset;
  for (std::size_t k = 0; k < j.channels.size(); ++k) {
    const float v = value(frame, j.first_channel + static_cast<int>(k));
    switch (j.channels[k]) {
      case BvhChannel::kXposition: t.x += v; break;
      case BvhChannel::kYposition: t.y += v; break;
      case BvhChannel::kZposition: t.z += v; break;
      default: break;
    }
  }
  return t;
}

std::vector<glm::vec3> BvhMotion::restPositions() const {
  std::vector<glm::vec3> p(joints.size());
  for (std::size_t i = 0; i < joints.size(); ++i)
    p[i] = joints[i].offset + (joints[i].parent >= 0 ? p[joints[i].parent] : glm::vec3(0.0f));
  return p;
}

core::Result<BvhMotion> parseBvh(std::string_view text, const BvhLimits& limits) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  BvhMotion m;
  const std::size_t motion = findMotion(text);
  const std::size_t hier_end = motion == std::string_view::npos ? text.size() : motion;
  {
    const std::vector<Token> tokens = tokenize(text, hier_end);
    HierarchyParser hp(tokens, limits, m);
    FIG_RETURN_IF_ERROR(hp.run());
  }
  int line = 1;
  for (std::size_t i = 0; i < hier_end; ++i)
    if (text[i] == '\n') ++line;
  if (motion == std::string_view::npos)
    return err(line, "missing MOTION section after the HIERARCHY");

  // MOTION section: line based so that a short or long frame names its line.
  std::size_t pos = motion;
  auto nextLine = [&](std::string_view& out) {
    if (pos >= text.size()) return false;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    out = text.substr(pos, eol - pos);
    pos = eol + 1;
    return true;
  };
  auto words = [](std::string_view l) {
    std::vector<std::string_view> w;
    std::size_t i = 0;
    while (i < l.size()) {
      while (i < l.size() && std::isspace(static_cast<unsigned char>(l[i]))) ++i;
      std::size_t j = i;
      while (j < l.size() && !std::isspace(static_cast<unsigned char>(l[j]))) ++j;
      if (j > i) w.push_back(l.substr(i, j - i));
      i = j;
    }
    return w;
  };
  std::string_view l;
  nextLine(l);  // "MOTION"
  if (words(l).size() != 1) return err(line, "MOTION must stand alone on its line");
  // Header lines, skipping blank ones.
  auto header = [&](std::vector<std::string_view>& w, const char* what) -> core::Status {
    while (true) {
      ++line;
      if (!nextLine(l)) return err(line, std::string("missing '") + what + "' line after MOTION");
      w = words(l);
      if (!w.empty()) return core::Status::ok();
    }
  };
  std::vector<std::string_view> w;
  FIG_RETURN_IF_ERROR(header(w, "Frames:"));
  long long frames = 0;
  if (w.size() != 2 || w[0] != "Frames:" || !parseInt(w[1], frames))
    return err(line, "expected 'Frames: N', found " + quote(l));
  if (frames < 1) return err(line, "Frames = " + std::to_string(frames) + " must be at least 1");
  FIG_RETURN_IF_ERROR(header(w, "Frame Time:"));
  float ft = 0.0f;
  if (w.size() != 3 || w[0] != "Frame" || w[1] != "Time:" || !parseFloat(w[2], ft))
    return err(line, "expected 'Frame Time: SECONDS', found " + quote(l));
  if (!(ft > 0.0f) || ft > 3600.0f)
    return err(line, "Frame Time = " + std::string(w[2]) + " s must be above 0 and at most 3600");
  if (static_cast<double>(frames) * std::max(m.channel_count, 1) >
      static_cast<double>(limits.max_values))
    return err(line, "Frames = " + std::to_string(frames) + " x " +
                         std::to_string(m.channel_count) + " channels exceeds the limit of " +
                         std::to_string(limits.max_values) + " values");
  m.frame_count = static_cast<int>(frames);
  m.frame_time_s = ft;
  const int cc = m.channel_count;
  m.frames.reserve(static_cast<std::size_t>(frames) * static_cast<std::size_t>(cc));
  long long seen = 0;
  while (nextLine(l)) {
    ++line;
    const std::vector<std::string_view> vals = words(l);
    if (vals.empty()) continue;
    if (seen == frames)
      return err(line, "more frame lines than Frames = " + std::to_string(frames));
    if (static_cast<int>(vals.size()) != cc)
      return err(line, "frame " + std::to_string(seen + 1) + " has " +
                           std::to_string(vals.size()) + " values; the HIERARCHY declares " +
                           std::to_string(cc) + " channels");
    for (std::size_t k = 0; k < vals.size(); ++k) {
      float v = 0.0f;
      if (!parseFloat(vals[k], v))
        return err(line, "frame " + std::to_string(seen + 1) + " value " + std::to_string(k + 1) +
                             " = " + quote(vals[k]) + " is not a finite number");
      m.frames.push_back(v);
    }
    ++seen;
  }
  if (seen != frames)
    return err(line, "Frames = " + std::to_string(frames) + " but the file has " +
                         std::to_string(seen) + " frame lines");
  return m;
}

core::Result<BvhMotion> loadBvh(const std::filesystem::path& path, const BvhLimits& limits) {
  auto text = core::readFileText(path);
  if (!text.isOk()) return text.status();
  auto r = parseBvh(text.value(), limits);
  if (!r.isOk()) return r.status().withContext(path.string());
  return r;
}

}  // namespace figurine::avatar
