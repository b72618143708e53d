#include "mbgen/generator/c_printer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace mbgen::generator {

using namespace GiNaC;

const char* scalar_name(Scalar scalar) { return scalar == Scalar::Double ? "double" : "float"; }

OpCounts& OpCounts::operator+=(const OpCounts& o) {
  add += o.add;
  mul += o.mul;
  div += o.div;
  trig += o.trig;
  sqrt += o.sqrt;
  return *this;
}

void CPrinter::set_name(const ex& symbol, const std::string& name) {
  names_[symbol] = Printed{name, name, Form::Atom, false};
}

void CPrinter::set_name(const ex& symbol, const Printed& as) { names_[symbol] = as; }

int CPrinter::uses(const ex& symbol) const {
  const auto found = uses_.find(symbol);
  return found == uses_.end() ? 0 : found->second;
}

std::string CPrinter::number(double value) const {
  // fmt's {} is the shortest decimal that reads back exactly (Dragonbox); for float it is taken
  // of the float nearest to the value, which is what the literal must denote.
  std::string text;
  if (scalar_ == Scalar::Double) {
    text = fmt::format("{}", value);
  } else {
    if (std::abs(value) > static_cast<double>(std::numeric_limits<float>::max()))
      throw std::domain_error(fmt::format("the constant {} is out of float's range", value));
    text = fmt::format("{}", static_cast<float>(value));
  }
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  if (scalar_ == Scalar::Float) text += "f";
  return text;
}

namespace {

// A term's numeric coefficient and the rest: 3*x*y -> (3, x*y); x -> (1, x).
std::pair<numeric, ex> split_coefficient(const ex& e) {
  if (is_a<numeric>(e)) return {ex_to<numeric>(e), 1};
  if (is_a<mul>(e) && is_a<numeric>(e.op(e.nops() - 1))) {
    const numeric c = ex_to<numeric>(e.op(e.nops() - 1));
    return {c, e / c};
  }
  return {1, e};
}

bool is_integer_power(const ex& e, long& exponent) {
  if (!is_a<power>(e) || !is_a<numeric>(e.op(1))) return false;
  const numeric n = ex_to<numeric>(e.op(1));
  if (!n.is_integer()) return false;
  exponent = n.to_long();
  return true;
}

std::string parenthesised(const std::string& text) { return "(" + text + ")"; }

// The text of a term of a sum: an inlined sum or negation keeps its own grouping, unless it is
// the first term and positive (C adds from the left: a + b + c is (a + b) + c).
std::string term_text(const Printed& p, bool first_and_positive) {
  if (!p.inlined || p.form == Form::Atom || p.form == Form::Product || p.form == Form::Quotient)
    return p.text;
  return first_and_positive && p.form == Form::Sum ? p.text : parenthesised(p.text);
}

// The text of a factor at `position` in a product (0: the first, whose grouping C keeps
// anyway). A sum is parenthesised; so is an inlined expression unless it is a name or call, or a
// product that comes first.
std::string factor_text(const Printed& p, std::size_t position) {
  if (!p.inlined) return p.form == Form::Sum ? parenthesised(p.text) : p.text;
  switch (p.form) {
    case Form::Atom: return p.text;
    case Form::Product: return position == 0 ? p.text : parenthesised(p.text);
    default: return parenthesised(p.text);
  }
}

// The key of a factor: the text it would have with every symbol by its name.
std::string factor_key(const Printed& p) {
  return !p.inlined && p.form == Form::Sum ? parenthesised(p.key) : p.key;
}

bool by_key(const Printed& a, const Printed& b) { return a.key < b.key; }

// factors[0] * factors[1] * ...; `first` is the position of factors[0] in the whole product.
Printed product(const std::vector<Printed>& factors, std::size_t first, OpCounts& counts) {
  Printed out{"", "", factors.size() > 1 ? Form::Product : factors[0].form, false};
  for (std::size_t i = 0; i < factors.size(); ++i) {
    if (i > 0) {
      out.text += "*";
      out.key += "*";
      ++counts.mul;
    }
    out.text += factor_text(factors[i], first + i);
    out.key += factor_key(factors[i]);
  }
  if (factors.size() == 1 && out.text != factors[0].text) out.form = Form::Atom;   // in parentheses
  return out;
}

}  // namespace

Printed CPrinter::print_number(double value) const {
  const std::string text = number(value);
  return Printed{text, text, text[0] == '-' ? Form::Negated : Form::Atom, false};
}

Printed CPrinter::print_symbol(const ex& e) const {
  const auto found = names_.find(e);
  if (found == names_.end()) {
    const std::string name = ex_to<symbol>(e).get_name();
    return Printed{name, name, Form::Atom, false};
  }
  ++uses_[e];
  return found->second;
}

Printed CPrinter::print_expression(const ex& e, OpCounts& counts) const {
  if (is_a<numeric>(e)) {
    const numeric n = ex_to<numeric>(e);
    if (!n.is_real()) throw std::logic_error("complex number in generated code");
    return print_number(n.to_double());
  }
  if (is_a<symbol>(e)) return print_symbol(e);
  if (is_a<add>(e)) return print_add(e, counts);
  if (is_a<mul>(e) || is_a<power>(e)) return print_mul(e, counts);
  if (is_a<function>(e)) {
    const std::string name = ex_to<function>(e).get_name();
    const std::string suffix = scalar_ == Scalar::Float ? "f" : "";
    if (name == "sin" || name == "cos") {
      ++counts.trig;
      const Printed argument = print_expression(e.op(0), counts);
      return Printed{name + suffix + "(" + argument.text + ")",
                     name + suffix + "(" + argument.key + ")", Form::Atom, false};
    }
    throw std::logic_error("function " + name + " in generated code");
  }
  throw std::logic_error("unexpected expression in generated code");
}

Printed CPrinter::print_add(const ex& e, OpCounts& counts) const {
  // Terms as (negative?, |term|), in a fixed order: positive first, then by key.
  struct Term {
    bool negative;
    Printed magnitude;
  };
  std::vector<Term> terms;
  for (std::size_t i = 0; i < e.nops(); ++i) {
    const auto [c, rest] = split_coefficient(e.op(i));
    const bool negative = c.is_negative();
    const ex magnitude = (negative ? -c : c) * rest;
    terms.push_back({negative, print_expression(magnitude, counts)});
  }
  std::sort(terms.begin(), terms.end(), [](const Term& a, const Term& b) {
    return a.negative != b.negative ? b.negative : a.magnitude.key < b.magnitude.key;
  });
  Printed out{"", "", Form::Sum, false};
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const bool negative = terms[i].negative;
    const char* sign = i == 0 ? (negative ? "-" : "") : (negative ? " - " : " + ");
    if (i > 0) ++counts.add;
    out.text += sign + term_text(terms[i].magnitude, i == 0 && !negative);
    out.key += sign + terms[i].magnitude.key;
  }
  return out;
}

Printed CPrinter::print_power(const ex& base, long exponent, OpCounts& counts) const {
  // Powers unrolled: x^3 -> x*x*x. The base is printed (and counted, and its symbols' uses
  // too) once per occurrence, as the C code evaluates it.
  const Printed b = print_expression(base, counts);
  if (exponent == 1) return b;
  Printed out{factor_text(b, 0), factor_key(b), Form::Product, false};
  for (long k = 1; k < exponent; ++k) {
    const Printed again = print_expression(base, counts);
    out.text += "*" + factor_text(again, 1);
    out.key += "*" + factor_key(again);
    ++counts.mul;
  }
  return out;
}

Printed CPrinter::print_mul(const ex& e, OpCounts& counts) const {
  const auto [coefficient, rest] = split_coefficient(e);
  std::vector<Printed> numerator, denominator;
  auto take = [&](const ex& factor) {
    long exponent = 0;
    if (is_integer_power(factor, exponent)) {
      if (exponent > 0) numerator.push_back(print_power(factor.op(0), exponent, counts));
      else denominator.push_back(print_power(factor.op(0), -exponent, counts));
    } else if (is_a<power>(factor) && factor.op(1) == numeric(1, 2)) {
      ++counts.sqrt;
      const Printed argument = print_expression(factor.op(0), counts);
      const char* call = scalar_ == Scalar::Float ? "sqrtf(" : "sqrt(";
      numerator.push_back(
          Printed{call + argument.text + ")", call + argument.key + ")", Form::Atom, false});
    } else if (is_a<power>(factor)) {
      throw std::logic_error("non-integer power in generated code");
    } else {
      numerator.push_back(print_expression(factor, counts));
    }
  };
  if (is_a<mul>(rest)) {
    for (std::size_t i = 0; i < rest.nops(); ++i) take(rest.op(i));
  } else {
    take(rest);
  }
  std::sort(numerator.begin(), numerator.end(), by_key);
  std::sort(denominator.begin(), denominator.end(), by_key);

  const bool negative = coefficient.is_negative();
  const numeric magnitude = negative ? -coefficient : coefficient;
  // A rational coefficient p/q prints as (p/q) folded into one literal; 1 prints as nothing.
  if (magnitude != 1) numerator.insert(numerator.begin(), print_number(magnitude.to_double()));
  if (numerator.empty()) numerator.push_back(print_number(1.0));
  Printed out = product(numerator, 0, counts);
  if (!denominator.empty()) {
    // A denominator's first factor is parenthesised like any later one: x/(a*b), not x/a*b.
    Printed den = product(denominator, 1, counts);
    if (denominator.size() > 1) {
      den.text = parenthesised(den.text);
      den.key = parenthesised(den.key);
    }
    out.text += "/" + den.text;
    out.key += "/" + den.key;
    out.form = Form::Quotient;
    ++counts.div;
  }
  if (negative) {
    out.text = "-" + out.text;
    out.key = "-" + out.key;
    out.form = Form::Negated;
  }
  return out;
}

}  // namespace mbgen::generator
