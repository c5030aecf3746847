// The flag entries made into CLI11 options with their --help text, and into docs/reference.md's
// option tables: the range, the default and the help are written once, in the entry.
#include "apps/option_table.h"

#include <cmath>
#include <cstdint>

namespace tpde::cli {

SolveTarget::SolveTarget() {
  cmd.solve.refine = Refine::Auto;
  cmd.solve.progress = true;
  cmd.render.progress = true;
}

RenderTarget::RenderTarget() { cmd.render.progress = true; }

template <class Target>
const Range* Flag<Target>::range_or_null() const {
  return range ? &*range : setting.empty() ? nullptr : range_of(setting);
}

template <class Target>
std::string Flag<Target>::flag() const {
  return names.substr(names.find("--"));
}

template struct Flag<SolveTarget>;
template struct Flag<RenderTarget>;
template struct Flag<RelightTarget>;

namespace {

enum class Style { Plain, Markdown };

std::string superscript(const std::string& digits) {
  static const char* const sup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string out;
  for (const char c : digits) out += c == '-' ? "⁻" : sup[c - '0'];
  return out;
}

// A bound as --help (2^64-1, 1e-18) or the reference (2⁶⁴−1, 10⁻¹⁸, 1,048,576) writes it.
std::string bound(double v, bool whole, Style style) {
  const bool md = style == Style::Markdown;
  if (whole && (v >= 0x1p64 || v == 0x1p32 - 1)) {
    const std::string e = v >= 0x1p64 ? "64" : "32";
    return md ? "2" + superscript(e) + "−1" : "2^" + e + "-1";
  }
  std::string s = bound_text(v, whole);
  if (!md) return s;
  if (whole && s.size() > 4)
    for (int at = int(s.size()) - 3; at > 0; at -= 3) s.insert(size_t(at), ",");
  if (s.rfind("1e", 0) == 0) s = "10" + superscript(s.substr(2));
  return s;
}

std::string range_text(const Range& r, Style style) {
  return bound(r.lo, r.whole, style) + " to " + (r.top ? std::string(r.top) : bound(r.hi, r.whole, style)) +
         (*r.unit ? " " : "") + r.unit;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  if (const size_t at = s.find(from); at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string plain(std::string s) {
  std::erase(s, '`');
  return s;
}

template <class Target>
std::string help_of(const Flag<Target>& f, Style style) {
  const Range* r = f.range_or_null();
  return r ? replace(f.help, "{range}", range_text(*r, style)) : f.help;
}

// The default in words where it is no value: the entry's words, else what 0 means in its range.
template <class Target>
std::string default_words(const Flag<Target>& f, const Target& fresh) {
  if (!f.default_words.empty()) return f.default_words;
  const Range* r = f.range_or_null();
  return r && r->zero && f.bind.show(fresh) == "0" ? r->zero : "";
}

// The default as the docs' tables give it: in words, else the value in code.
template <class Target>
std::string default_markdown(const Flag<Target>& f, const Target& fresh) {
  const std::string words = default_words(f, fresh), shown = f.bind.show(fresh);
  return !words.empty() ? words : !shown.empty() ? "`" + shown + "`" : "";
}

template <class Target>
std::string type_of(const Flag<Target>& f, Style style) {
  if (f.bind.choices.empty()) return f.type;
  std::string list;
  for (const std::string& c : f.bind.choices) list += (list.empty() ? "" : style == Style::Plain ? "," : "\\|") + c;
  return style == Style::Plain ? "{" + list + "}" : list;
}

template <class Target>
void declare_all(CLI::App& app, const std::vector<Flag<Target>>& flags, Target& target, bool grouped) {
  Target fresh;
  for (const Flag<Target>& f : flags) {
    const std::string words = default_words(f, fresh);
    const std::string help = plain(help_of(f, Style::Plain) + (words.empty() ? "" : " (default: " + words + ")"));
    CLI::Option* opt = nullptr;
    if (f.bind.is_switch)
      opt = app.add_flag_callback(
          f.names, [&target, &f] { f.bind.set(target, "", f); }, help);
    else if (f.bind.repeats)
      opt = app.add_option_function<std::vector<std::string>>(
                   f.names,
                   [&target, &f](const std::vector<std::string>& all) {
                     for (const std::string& s : all) f.bind.set(target, s, f);
                   },
                   help)
                ->allow_extra_args(false);
    else
      opt = app.add_option_function<std::string>(
          f.names, [&target, &f](const std::string& s) { f.bind.set(target, s, f); }, help);
    if (!f.bind.is_switch) opt->type_name(type_of(f, Style::Plain));
    if (const std::string shown = f.bind.show(fresh); words.empty() && !shown.empty()) opt->default_str(shown);
    if (!f.bind.choices.empty()) opt->check(CLI::IsMember(f.bind.choices).description(""));
    if (grouped) opt->group(f.group);
  }
}

}  // namespace

void declare(CLI::App& app, const std::vector<Flag<SolveTarget>>& flags, SolveTarget& target) {
  declare_all(app, flags, target, true);
}

void declare(CLI::App& app, const std::vector<Flag<RenderTarget>>& flags, RenderTarget& target) {
  declare_all(app, flags, target, false);
}

void declare(CLI::App& app, const std::vector<Flag<RelightTarget>>& flags, RelightTarget& target) {
  declare_all(app, flags, target, false);
}

std::string reference_tables() {
  SolveTarget fresh;
  std::string out, group;
  for (const Flag<SolveTarget>& f : solve_flags()) {
    if (f.group != group) {
      group = f.group;
      out += "\n**" + group + "**\n\n| option | default | meaning |\n|---|---|---|\n";
    }
    std::string names = replace(f.names, ",", ", ");
    const std::string type = type_of(f, Style::Markdown);
    const std::string dflt = default_markdown(f, fresh);
    out += "| `" + names + (type.empty() ? "" : " " + type) + "` | " + dflt + " | " + help_of(f, Style::Markdown) +
           (f.more.empty() ? "" : ". " + f.more) + " |\n";
  }
  out +=
      "\n**Help**\n\n| option | default | meaning |\n|---|---|---|\n"
      "| `--version`, `--help` | | the version; every option with its type (`COUNT`, `BYTES`, `R,G,B`, a list of "
      "choices, ...), default and range, wrapped to the terminal's width (else `COLUMNS`, else 80; 60 to 160). "
      "`tpde-cl render --help` and `tpde-cl relight --help` list theirs |\n\n";
  return out;
}

std::string common_table() {
  SolveTarget fresh;
  std::vector<std::pair<std::string, std::string>> rows;  // the flags, the meaning
  for (const Flag<SolveTarget>& f : solve_flags()) {
    if (f.brief.empty() && !f.joins_brief) continue;
    const std::string type = type_of(f, Style::Markdown);
    const std::string name = "`" + f.flag() + (type.empty() ? "" : " " + type) + "`";
    // The default as reference_tables gives it, unless the brief says it.
    const std::string dflt = default_markdown(f, fresh);
    const bool says = f.brief.find("default") != std::string::npos;
    if (f.joins_brief && !rows.empty())
      rows.back().first += ", " + name;
    else
      rows.push_back({name, f.brief + (dflt.empty() || says || f.bind.is_switch ? "" : " (default: " + dflt + ")")});
  }
  std::string out = "| option | meaning |\n|---|---|\n";
  for (const auto& [names, brief] : rows) out += "| " + names + " | " + brief + " |\n";
  return out;
}

}  // namespace tpde::cli
