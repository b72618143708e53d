// Escaping per output language (support/escape.hpp).
#include "mbgen/support/escape.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace mbgen::escape {

namespace {

bool is_control(unsigned char c) { return c < 0x20 || c == 0x7f; }

std::string percent(unsigned char c) { return fmt::format("%{:02X}", c); }

}  // namespace

std::string c_comment(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const char previous = i > 0 ? text[i - 1] : '\0';
    const bool closes_or_opens = (c == '/' && previous == '*') || (c == '*' && previous == '/');
    const bool trigraph = c == '?' && previous == '?';
    if (is_control(c) || c == '%' || c == '\\' || closes_or_opens || trigraph) {
      out += percent(c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string c_string(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\' || c == '?') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c >= 0x7f) {
      out += fmt::format("\\{:03o}", c);
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string cmake_comment(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    out += is_control(c) || c == '%' || c == '\\' ? percent(c) : std::string(1, ch);
  }
  // "#[[" or "#[=[" opens a bracket comment that runs over the following lines.
  if (!out.empty() && out[0] == '[') out = percent('[') + out.substr(1);
  return out;
}

std::string markdown_code(const std::string& text) {
  std::string body;
  std::size_t run = 0, longest = 0;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    run = ch == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
    body += is_control(c) ? percent(c) : std::string(1, ch);
  }
  const std::string fence(longest + 1, '`');
  // A span that starts or ends with a backtick needs a space inside its fence.
  const bool pad = !body.empty() && (body.front() == '`' || body.back() == '`');
  return fence + (pad ? " " : "") + body + (pad ? " " : "") + fence;
}

std::string markdown_text(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (is_control(c)) {
      out += percent(c);
    } else if (ch == '<') {
      out += "&lt;";
    } else if (ch == '>') {
      out += "&gt;";
    } else if (ch == '&') {
      out += "&amp;";
    } else if (std::strchr("\\`*_{}[]()#+-.!|~", ch) != nullptr) {
      out += '\\';
      out += ch;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace mbgen::escape
