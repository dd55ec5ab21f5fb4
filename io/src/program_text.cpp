// The pieces every program reader shares (program_text.hpp).
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace pa10::io::program_text {

std::vector<Token> tokenize(const std::string& s, const std::string& origin, const Lexicon& lex) {
  std::vector<Token> t;
  int line = 1;
  std::size_t i = 0;
  const std::size_t n = s.size();
  auto is_ident = [&](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (lex.dollar_in_names && c == '$'); };
  while (i < n) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == lex.comment) {
      while (i < n && s[i] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const std::size_t b = i;
      const int l = line;
      ++i;
      while (i < n && s[i] != c) {
        if (s[i] == '\\' && i + 1 < n) ++i;
        if (s[i] == '\n') ++line;
        ++i;
      }
      if (i >= n) throw FileError(origin, l, "", "a string opened here is not closed");
      ++i;
      t.push_back({Token::Kind::kString, s.substr(b, i - b), b, i, l});
    } else if (std::isdigit(static_cast<unsigned char>(c)) || (c == '.' && i + 1 < n && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      const std::size_t b = i;
      while (i < n && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) ++i;
      if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        std::size_t k = i + 1;
        if (k < n && (s[k] == '+' || s[k] == '-')) ++k;
        if (k < n && std::isdigit(static_cast<unsigned char>(s[k]))) {
          i = k;
          while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
        }
      }
      t.push_back({Token::Kind::kNumber, s.substr(b, i - b), b, i, line});
    } else if (is_ident(c)) {
      const std::size_t b = i;
      while (i < n && is_ident(s[i])) ++i;
      t.push_back({Token::Kind::kIdent, s.substr(b, i - b), b, i, line});
    } else {
      t.push_back({Token::Kind::kPunct, std::string(1, c), i, i + 1, line});
      ++i;
    }
  }
  return t;
}

bool punct(const std::vector<Token>& t, std::size_t i, char c) {
  return i < t.size() && t[i].kind == Token::Kind::kPunct && t[i].text[0] == c;
}
bool ident(const std::vector<Token>& t, std::size_t i, const char* name) {
  return i < t.size() && t[i].kind == Token::Kind::kIdent && (!name || t[i].text == name);
}
bool keyword(const std::vector<Token>& t, std::size_t i, const char* lower_name) {
  return ident(t, i) && ascii_lower(t[i].text) == lower_name;
}

bool opens(const std::vector<Token>& t, std::size_t i) { return punct(t, i, '(') || punct(t, i, '[') || punct(t, i, '{'); }

Scalar scalar_at(const std::vector<Token>& t, const std::vector<std::size_t>& m, std::size_t i, std::size_t end, const char* stops) {
  std::size_t k = i;
  while (k < end && k < t.size() && !(t[k].kind == Token::Kind::kPunct && std::string(stops).find(t[k].text[0]) != std::string::npos)) {
    if (opens(t, k)) k = m[k];
    ++k;
  }
  Scalar s;
  s.last = k > i ? k - 1 : i;
  std::size_t j = i;
  const auto x = signed_number(t, j);
  if (x && j == s.last + 1) s.number = *x;
  return s;
}

std::vector<std::size_t> match_brackets(const std::vector<Token>& t, const std::string& origin) {
  std::vector<std::size_t> m(t.size(), std::string::npos), stack;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i].kind != Token::Kind::kPunct) continue;
    const char c = t[i].text[0];
    if (c == '(' || c == '[' || c == '{') {
      stack.push_back(i);
    } else if (c == ')' || c == ']' || c == '}') {
      const char open = c == ')' ? '(' : c == ']' ? '[' : '{';
      if (stack.empty() || t[stack.back()].text[0] != open) {
        throw FileError(origin, t[i].line, "", std::string("'") + c + "' closes nothing open");
      }
      m[stack.back()] = i;
      m[i] = stack.back();
      stack.pop_back();
    }
  }
  if (!stack.empty()) throw FileError(origin, t[stack.back()].line, "", "'" + t[stack.back()].text + "' opened here is not closed");
  return m;
}

std::optional<double> signed_number(const std::vector<Token>& t, std::size_t& i) {
  std::size_t j = i;
  double sign = 1;
  while (punct(t, j, '-') || punct(t, j, '+')) {
    if (t[j].text[0] == '-') sign = -sign;
    ++j;
  }
  if (j >= t.size() || t[j].kind != Token::Kind::kNumber) return std::nullopt;
  char* endp = nullptr;
  const double x = std::strtod(t[j].text.c_str(), &endp);
  if (endp != t[j].text.c_str() + t[j].text.size() || !std::isfinite(x)) return std::nullopt;
  i = j + 1;
  return sign * x;
}

std::optional<int> whole(double x) {
  if (!(std::abs(x) < 1e6) || x != std::floor(x)) return std::nullopt;
  return static_cast<int>(x);
}
std::optional<int> whole(const Token& t) {
  if (t.kind != Token::Kind::kNumber) return std::nullopt;
  return whole(std::strtod(t.text.c_str(), nullptr));
}

Vector3d rotation_vector_near(const Eigen::Matrix3d& R, const Vector3d& near) {
  Vector3d w = rotation_log(R);
  const double a = w.norm();
  if (a > 1e-12) {
    for (const double k : {-1.0, 1.0}) {
      const Vector3d c = w * ((a + k * 2 * std::numbers::pi) / a);
      if ((c - near).norm() < (w - near).norm()) w = c;
    }
  }
  return w;
}

std::string fixed(double x, int decimals) {
  char b[400];  // the largest double's 309 digits and the decimals
  std::snprintf(b, sizeof b, "%.*f", decimals, x);
  std::string s = b;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.0000"
  return s;
}

const ProgramField* field_named(const ProgramItem& x, const char* name) {
  for (const auto& f : x.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::vector<Replacement> write_six(const ProgramItem& x, const char* const (&names)[6], const double (&values)[6], int mm_decimals,
                                   int deg_decimals, const char* language) {
  std::vector<Replacement> r;
  for (int k = 0; k < 6; ++k) {
    const ProgramField* f = field_named(x, names[k]);
    if (!f) throw Error(std::string(language) + ": a point without " + names[k]);
    r.push_back({f->begin, f->end, fixed(values[k], k < 3 ? mm_decimals : deg_decimals), x.source});
  }
  return r;
}

std::string axis_degrees(const std::vector<double>& q, const AxisMap& m, int j) {
  const auto i = static_cast<std::size_t>(j);
  return fixed(joint_written(q.at(i), JointUnits::kDeg, m.prismatic.at(i)), 5);
}

ArmAxes plan_arm(const std::vector<PlannedStop>& stops, const PlanOptions& o) {
  ArmAxes a = o.arm;
  a.prismatic.resize(stops.empty() ? 0 : stops.front().q_rad.size(), false);
  return a;
}

}  // namespace pa10::io::program_text
