// One entry per tpde-cl flag (name, value type, group, range, default, help, the reader that stores
// it): CLI11's declarations, --help, the range messages and docs/reference.md's option tables are
// all made from these entries, so none of them can drift from another.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "apps/cli_options.h"
#include "solve/option_ranges.h"

namespace tpde::cli {

// What the solve's flags fill in: the command, and --sun-diameter until --sun takes it.
struct SolveTarget {
  Command cmd;
  float sun_diameter = Sun{}.diameter_degrees;
  SolveTarget();  // tpde-cl's defaults: Options{} but refine (auto) and progress lines (on)
};

// What `tpde-cl render`'s flags fill in.
struct RenderTarget {
  RenderCommand cmd;
  RenderTarget();
};

// What `tpde-cl relight`'s flags fill in.
struct RelightTarget {
  RelightCommand cmd;
};

template <class Target>
struct Flag;

// How a flag's text reaches its field: `set` reads the text (a switch gets "") and stores it,
// throwing UsageError; `show` is the default as --help shows it, from a fresh Target ("": none).
template <class Target>
struct Binding {
  std::function<void(Target&, const std::string&, const Flag<Target>&)> set = nullptr;
  std::function<std::string(const Target&)> show = nullptr;
  std::vector<std::string> choices = {};  // the values a choice takes, in --help's order
  bool is_switch = false, repeats = false;
};

template <class Target>
struct Flag {
  std::string names = "";  // "--photons", "-o,--output"
  std::string type = "";   // its value in --help: COUNT, LENGTH, ... (a choice lists its values)
  std::string group = "";  // the --help section and docs/reference.md table
  // The range: the library's for the Options field `setting`, else the flag's own `range`.
  std::string setting = "";
  std::optional<Range> range = std::nullopt;
  // Markdown (`code` spans print plain in --help), {range} where the range reads; `more` is for
  // docs/reference.md only; `default_words` the default where it is no value ("by --radius-rule").
  std::string help = "", more = "", default_words = "";
  // README's common options: a flag with a `brief` (Markdown) starts a row of that table; one
  // with `joins_brief` is added to the row above it (`--time-limit` beside `--target-error`).
  std::string brief = "";
  bool joins_brief = false;
  Binding<Target> bind = {};

  const Range* range_or_null() const;
  std::string flag() const;  // the long name: "--output"
};

const std::vector<Flag<SolveTarget>>& solve_flags();
const std::vector<Flag<RenderTarget>>& render_flags();
const std::vector<Flag<RelightTarget>>& relight_flags();

// The flags into `app`, each storing into `target` as CLI11 reads it.
void declare(CLI::App& app, const std::vector<Flag<SolveTarget>>& flags, SolveTarget& target);
void declare(CLI::App& app, const std::vector<Flag<RenderTarget>>& flags, RenderTarget& target);
void declare(CLI::App& app, const std::vector<Flag<RelightTarget>>& flags, RelightTarget& target);

// docs/reference.md's option tables, one per group, as the solve's flags give them.
std::string reference_tables();
// README's table of common options: the flags with a brief (Flag::brief), in the solve's order.
std::string common_table();

}  // namespace tpde::cli
