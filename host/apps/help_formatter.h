// tpde-cl's --help layout: each option's description wrapped to the terminal's width in a
// hanging-indent column, since the formatter of Debian 12's CLI11 (2.1) prints it on one line.
#pragma once
#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

namespace tpde::cli {

// The width help is wrapped to: the terminal's (stdout), else $COLUMNS, else 80; within [60, 160].
size_t help_width();

// `text` in lines of at most `width` characters (UTF-8 code points), broken at spaces; a newline
// in `text` ends a line there. The first line is taken to start at column `indent` (the caller put
// it there), the others are indented to it; a word longer than the room stands alone on its line.
std::string wrap_text(const std::string& text, size_t width, size_t indent);

class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(size_t width = help_width());
  std::string make_option(const CLI::Option* opt, bool is_positional) const override;
  std::string make_description(const CLI::App* app) const override;

 private:
  size_t width_;
};

}  // namespace tpde::cli
