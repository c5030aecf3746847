// tpde-cl's --help layout: descriptions wrapped to the terminal's width.
#include "apps/help_formatter.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>

namespace tpde::cli {

namespace {

// Characters as a terminal shows them: UTF-8 continuation bytes take no column.
size_t columns(const std::string& s) {
  return size_t(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

}  // namespace

size_t help_width() {
  size_t width = 0;
  winsize ws{};
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0) width = ws.ws_col;  // 0 where a terminal does not say
  if (const char* env = std::getenv("COLUMNS"); width == 0 && env) {
    size_t n = 0;
    const char* end = env + std::strlen(env);
    if (const auto r = std::from_chars(env, end, n); r.ec == std::errc() && r.ptr == end) width = n;
  }
  if (width == 0) width = 80;
  return std::clamp<size_t>(width, 60, 160);
}

std::string wrap_text(const std::string& text, size_t width, size_t indent) {
  std::string out;
  size_t used = indent;  // columns on the current line, its indent included
  bool fresh = true;     // nothing on the current line yet but its indent
  auto new_line = [&] {
    out += '\n';
    out.append(indent, ' ');
    used = indent;
    fresh = true;
  };
  size_t at = 0;
  while (at < text.size()) {
    if (text[at] == '\n') {
      new_line();
      ++at;
      continue;
    }
    if (text[at] == ' ') {
      ++at;
      continue;
    }
    const size_t end = std::min(text.find_first_of(" \n", at), text.size());
    const std::string word = text.substr(at, end - at);
    const size_t w = columns(word);
    if (!fresh && used + 1 + w > width) new_line();
    if (!fresh) out += ' ', ++used;
    out += word;
    used += w;
    fresh = false;
    at = end;
  }
  return out;
}

HelpFormatter::HelpFormatter(size_t width) : width_(width) {}

std::string HelpFormatter::make_option(const CLI::Option* opt, bool is_positional) const {
  std::string out = "  " + make_option_name(opt, is_positional);
  std::string opts = make_option_opts(opt);
  // A name and value too wide for the terminal together: the value on a line of its own.
  size_t line_start = 0;
  if (columns(out + opts) > width_ && !opts.empty()) {
    opts.erase(0, opts.find_first_not_of(' '));
    out += '\n';
    line_start = out.size();
    out += std::string(6, ' ');
  }
  out += opts;
  const std::string desc = make_option_desc(opt);
  if (!desc.empty()) {
    // A name that leaves its description less than two spaces has it start on the next line.
    const size_t name = columns(out.substr(line_start));
    if (name + 2 > column_width_)
      out += '\n' + std::string(column_width_, ' ');
    else
      out.append(column_width_ - name, ' ');
    out += wrap_text(desc, width_, column_width_);
  }
  return out + '\n';
}

std::string HelpFormatter::make_description(const CLI::App* app) const {
  const std::string desc = CLI::Formatter::make_description(app);
  return desc.empty() ? desc : wrap_text(desc, width_, 0);
}

}  // namespace tpde::cli
