#pragma once
// The pieces every program reader shares (robot_program.hpp): tokens with their bytes and lines,
// matched brackets, literal numbers, and the number formats the writers use. Private to io.
#include "pa10/io/robot_program.hpp"
#include "pa10/io/text_file.hpp"  // ascii_lower

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace pa10::io::program_text {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kPunct };
  Kind kind;
  std::string text;
  std::size_t begin, end;
  int line;
};

struct Lexicon {
  char comment = '#';           ///< to the end of the line
  bool dollar_in_names = false;  ///< KRL's system variables ($TOOL)
};
/// The tokens of a text; throws FileError (origin:line) for a string not closed.
std::vector<Token> tokenize(const std::string& s, const std::string& origin, const Lexicon& lex = {});

bool punct(const std::vector<Token>& t, std::size_t i, char c);
bool ident(const std::vector<Token>& t, std::size_t i, const char* name = nullptr);
/// The same name, case ignored (RAPID, KRL).
bool keyword(const std::vector<Token>& t, std::size_t i, const char* lower_name);

/// An opening bracket ( [ { at token i.
bool opens(const std::vector<Token>& t, std::size_t i);
/// For every opening bracket ( [ { its closing one (and back); unbalanced brackets are errors.
std::vector<std::size_t> match_brackets(const std::vector<Token>& t, const std::string& origin);

/// A scalar value from token i to `end` (exclusive) or the first top-level token that is one of
/// `stops` (brackets skipped whole): its last token, and its number where it is one signed number.
struct Scalar {
  std::size_t last = 0;
  std::optional<double> number;
};
Scalar scalar_at(const std::vector<Token>& t, const std::vector<std::size_t>& m, std::size_t i, std::size_t end, const char* stops);

/// A signed number at tokens [i, ...): its value and the token after it, or nothing.
std::optional<double> signed_number(const std::vector<Token>& t, std::size_t& i);

/// A whole number of a configuration or an index (|x| < 1e6), or nothing.
std::optional<int> whole(double x);
std::optional<int> whole(const Token& t);

/// The rotation vector of R on the branch nearest to `near` (a rotation of angle a about u is
/// also one of a - 2 pi about u): a program's literal keeps its own.
Vector3d rotation_vector_near(const Eigen::Matrix3d& R, const Vector3d& near);

/// Numbers with `decimals` places, no "-0.000".
std::string fixed(double x, int decimals);

/// The field of a literal the reader named `name` (KRL's "X", INFORM's "Rx"), or nothing.
const ProgramField* field_named(const ProgramItem& x, const char* name);
/// A Cartesian point's six values (mm, deg) written into its fields `names` (the reader gives
/// all six; `language` names a missing one): the position with `mm_decimals`, the angles with
/// `deg_decimals`.
std::vector<Replacement> write_six(const ProgramItem& x, const char* const (&names)[6], const double (&values)[6], int mm_decimals,
                                   int deg_decimals, const char* language);

/// Joint j of q (the chain's order, SI) as RAPID and KRL write an axis: degrees, mm for a linear
/// axis, 5 decimals.
std::string axis_degrees(const std::vector<double>& q, const AxisMap& m, int j);
/// RAPID's 9E9 in an external axis: not used.
inline bool unused_external(double v) { return std::abs(v) >= 9e8; }

/// A plan's arm, one joint type per joint of its stops (PlanOptions::arm, revolute where it says none).
ArmAxes plan_arm(const std::vector<PlannedStop>& stops, const PlanOptions& o);

}  // namespace pa10::io::program_text

namespace pa10::io {
/// The languages (one object each), for the registry in robot_program.cpp.
const ProgramLanguage& urscript_language();
const ProgramLanguage& rapid_language();
const ProgramLanguage& krl_language();
const ProgramLanguage& csv_language();
const ProgramLanguage& inform_language();
}  // namespace pa10::io
