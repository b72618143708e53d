// Prints GiNaC expressions as C99 arithmetic and counts the operations it prints.
//
// The output does not depend on GiNaC's internal term order (which follows symbol creation order
// across a whole process): operands are printed in a fixed order of their own text, so the same
// model always gives byte-identical code. A symbol can print as an expression instead of its name
// (a temporary inlined into its single use, docs/generator.md); operands are still ordered by the
// symbol's name and the inlined text is parenthesised where C would otherwise group it
// differently, so inlining never changes the order in which the code evaluates.
#pragma once

#include "mbgen/generator/expression_builder.hpp"

#include <map>
#include <string>

namespace mbgen::generator {

enum class Scalar { Double, Float };

const char* scalar_name(Scalar scalar);   // "double" / "float"

struct OpCounts {
  long add = 0;    // additions and subtractions
  long mul = 0;
  long div = 0;
  long trig = 0;   // sin, cos
  long sqrt = 0;
  OpCounts& operator+=(const OpCounts& o);
  long total() const { return add + mul + div + trig + sqrt; }
};

/// How printed text binds, so that its user knows when it needs parentheses.
enum class Form {
  Atom,       // a number, a name, a call: sin(q[0])
  Product,    // a*b
  Quotient,   // a/b, a*b/c
  Sum,        // a + b
  Negated,    // -a*b
};

struct Printed {
  std::string text;        // the C text
  std::string key;         // the text with every symbol by its name: operands are sorted by it
  Form form = Form::Atom;
  bool inlined = false;    // a symbol printed as its value: parenthesised as an operand
};

class CPrinter {
 public:
  explicit CPrinter(Scalar scalar) : scalar_(scalar) {}

  /// Names a symbol (temporaries renumbered in emission order); unnamed symbols print as their
  /// GiNaC name (the inputs: "q[0]", ...).
  void set_name(const ex& symbol, const std::string& name);
  /// Prints `symbol` as `as.text` (of form `as.form`) and orders it among operands by `as.key`.
  void set_name(const ex& symbol, const Printed& as);
  /// C text of e, adding its operations to `counts`.
  std::string print(const ex& e, OpCounts& counts) const {
    return print_expression(e, counts).text;
  }
  Printed print_expression(const ex& e, OpCounts& counts) const;
  /// How many times `symbol` has been printed so far (named symbols only).
  int uses(const ex& symbol) const;
  /// A literal of the scalar type: the shortest decimal that reads back as the same double (or,
  /// for float, as the same float, with an f): 9.81, 0.05f, 1e-05.
  std::string number(double value) const;

 private:
  Printed print_add(const ex& e, OpCounts& counts) const;
  Printed print_mul(const ex& e, OpCounts& counts) const;
  Printed print_power(const ex& base, long exponent, OpCounts& counts) const;
  Printed print_symbol(const ex& e) const;
  Printed print_number(double value) const;

  Scalar scalar_;
  std::map<ex, Printed, GiNaC::ex_is_less> names_;
  mutable std::map<ex, int, GiNaC::ex_is_less> uses_;
};

}  // namespace mbgen::generator
