// Text from an input (a model's name, module ids, joint names, types, paths, the command line)
// on its way into an emitted file. Every such string goes through the escaper of the language
// it lands in, here and nowhere else, so that no input can end a comment, a string or a line
// early and put live code, a CMake command or markup into the output (docs/topology.md,
// "Text in emitted files").
//
// Comment escapers percent-encode what could end or continue a comment (a byte below 0x20 or
// 0x7f, '%', '\\', and the '/' or '*' of "*/" and "/*", the second '?' of "??"), so that the
// original text can still be read back. Bytes from 0x80 (UTF-8) pass through unchanged.
#pragma once

#include <string>

namespace mbgen::escape {

/// Text safe inside a C or C++ comment, block (/* */) or line (//).
std::string c_comment(const std::string& text);

/// A C string literal, quotes included: '"', '\\' and '?' escaped, every byte outside printable
/// ASCII as a three-digit octal escape.
std::string c_string(const std::string& text);

/// Text safe inside a CMake line comment ("# ..."): no line break, no bracket comment.
std::string cmake_comment(const std::string& text);

/// A Markdown code span, backticks included, holding `text` literally (control bytes
/// percent-encoded): the fence is longer than any run of backticks inside.
std::string markdown_code(const std::string& text);

/// Text safe in Markdown prose or a table cell: markup characters backslash-escaped, '<', '>'
/// and '&' as HTML entities, control bytes percent-encoded.
std::string markdown_text(const std::string& text);

}  // namespace mbgen::escape
