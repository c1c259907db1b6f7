// Structure-aware mutations of JSON text for the loader fuzz tests: each call applies one to four
// edits that a hand-edited or damaged file might contain (numbers replaced by extreme or wrong
// values, strings renamed or emptied, values swapped for other JSON types, numbers nudged by up to 25 %, spans deleted or
// duplicated, stray brackets, truncation). Deterministic for a given generator state.
#pragma once

#include <cctype>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace figurine::testing_util {

class JsonMutator {
 public:
  explicit JsonMutator(std::uint32_t seed) : m_rng(seed) {}

  std::string mutate(const std::string& text) {
    std::string s = text;
    const int edits = 1 + static_cast<int>(m_rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) edit(s);
    return s;
  }

  std::mt19937& rng() { return m_rng; }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(m_rng() % n); }

  // Start positions of number tokens (a digit or '-' not inside a string), of string tokens
  // (opening quote) and of values (the character after ':' or '[' or ',').
  void scan(const std::string& s) {
    m_numbers.clear();
    m_strings.clear();
    m_values.clear();
    bool in_string = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (in_string) {
        if (c == '\\') ++i;
        else if (c == '"') in_string = false;
        continue;
      }
      if (c == '"') {
        in_string = true;
        m_strings.push_back(i);
      } else if ((std::isdigit(static_cast<unsigned char>(c)) || c == '-') &&
                 (i == 0 || !(std::isalnum(static_cast<unsigned char>(s[i - 1])) || s[i - 1] == '.' ||
                              s[i - 1] == '-' || s[i - 1] == '+'))) {
        m_numbers.push_back(i);
      } else if (c == ':' || c == '[' || c == ',') {
        std::size_t j = i + 1;
        while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j < s.size()) m_values.push_back(j);
      }
    }
  }

  static std::size_t numberEnd(const std::string& s, std::size_t at) {
    std::size_t j = at;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '-' || s[j] == '+' ||
                            s[j] == '.' || s[j] == 'e' || s[j] == 'E'))
      ++j;
    return j;
  }
  static std::size_t stringEnd(const std::string& s, std::size_t at) {
    std::size_t j = at + 1;
    while (j < s.size() && s[j] != '"') j += (s[j] == '\\') ? 2 : 1;
    return j < s.size() ? j + 1 : s.size();
  }
  // End of the JSON value starting at `at` (balanced brackets; strings skipped).
  static std::size_t valueEnd(const std::string& s, std::size_t at) {
    if (s[at] == '"') return stringEnd(s, at);
    if (s[at] != '{' && s[at] != '[') {
      std::size_t j = at;
      while (j < s.size() && s[j] != ',' && s[j] != '}' && s[j] != ']') ++j;
      return j;
    }
    int depth = 0;
    for (std::size_t j = at; j < s.size(); ++j) {
      if (s[j] == '"') {
        j = stringEnd(s, j) - 1;
        continue;
      }
      if (s[j] == '{' || s[j] == '[') ++depth;
      if (s[j] == '}' || s[j] == ']') {
        if (--depth == 0) return j + 1;
      }
    }
    return s.size();
  }

  void edit(std::string& s) {
    static const char* const kNumbers[] = {"-1", "0", "1", "2", "3", "-0", "0.5", "1e308", "-1e308", "1e-320",
                                           "65535", "65536", "2147483647", "2147483648", "4294967295",
                                           "18446744073709551616", "999999999", "-2147483649", "7", "1.5"};
    static const char* const kValues[] = {"null", "true", "false", "[]", "{}", "\"\"", "\"x\"", "[[]]",
                                          "[null]", "{\"a\":1}", "-1", "0", "1e999", "\"NaN\"", "[0,0,0]"};
    static const char* const kStrings[] = {"\"\"", "\"x\"", "\"thin\"", "\"average\"", "\"pelvis\"",
                                           "\"female\"", "\"male\"", "\"girth\"", "\"front\"",
                                           "\"\\u0000\"", "\"\\ud800\"", "\"..\\/..\\/etc\""};
    scan(s);
    switch (m_rng() % 11) {
      case 0:
      case 1: {  // a number replaced
        if (m_numbers.empty()) break;
        const std::size_t at = m_numbers[pick(m_numbers.size())];
        s.replace(at, numberEnd(s, at) - at, kNumbers[pick(std::size(kNumbers))]);
        break;
      }
      case 2: {  // a string replaced
        if (m_strings.empty()) break;
        const std::size_t at = m_strings[pick(m_strings.size())];
        s.replace(at, stringEnd(s, at) - at, kStrings[pick(std::size(kStrings))]);
        break;
      }
      case 3: {  // a value of another type
        if (m_values.empty()) break;
        const std::size_t at = m_values[pick(m_values.size())];
        s.replace(at, valueEnd(s, at) - at, kValues[pick(std::size(kValues))]);
        break;
      }
      case 4: {  // a value deleted with its comma (drops a key or an array element)
        if (m_values.empty()) break;
        const std::size_t at = m_values[pick(m_values.size())];
        std::size_t end = valueEnd(s, at);
        if (end < s.size() && s[end] == ',') ++end;
        s.erase(at, end - at);
        break;
      }
      case 5: {  // a value duplicated into another place
        if (m_values.size() < 2) break;
        const std::size_t from = m_values[pick(m_values.size())];
        const std::string v = s.substr(from, valueEnd(s, from) - from);
        const std::size_t to = m_values[pick(m_values.size())];
        s.replace(to, valueEnd(s, to) - to, v);
        break;
      }
      case 6: {  // raw span deleted
        const std::size_t at = pick(s.size());
        s.erase(at, 1 + pick(24));
        break;
      }
      case 7: {  // a stray structural character
        static const char kChars[] = "{}[],:\"\\0-e.";
        s.insert(pick(s.size() + 1), 1, kChars[pick(sizeof(kChars) - 1)]);
        break;
      }
      case 8:  // truncation
        s.resize(pick(s.size()));
        break;
      case 9:
      case 10: {  // a number nudged by up to +-25 % (near-degenerate but plausible geometry)
        if (m_numbers.empty()) break;
        const std::size_t at = m_numbers[pick(m_numbers.size())];
        const std::size_t end = numberEnd(s, at);
        const double v = std::strtod(s.substr(at, end - at).c_str(), nullptr);
        const double f = 0.75 + 0.5 * static_cast<double>(m_rng() % 1001) / 1000.0;
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.6g", v * f);
        s.replace(at, end - at, buf);
        break;
      }
    }
  }

  std::mt19937 m_rng;
  std::vector<std::size_t> m_numbers, m_strings, m_values;
};

}  // namespace figurine::testing_util
