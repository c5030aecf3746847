// The option table is the one source of the flags: docs/reference.md's option tables and README's common options are
// what it generates (TPDE_WRITE_REFERENCE=1 rewrites them), and every range it holds reads in its help.
#include <gtest/gtest.h>

#include <fstream>

#include "apps/option_table.h"
#include "test_util.h"

using namespace tpde;

namespace {

const char* const kBegin =
    "<!-- option tables: generated from host/apps/solve_flags.cpp, checked by test_option_table -->\n";
const char* const kEnd = "<!-- end of the option tables -->\n";

// The text between the markers `begin` and `end` of the source file `file` is `generated`, or with
// TPDE_WRITE_REFERENCE set is rewritten to it.
void expect_generated(const std::string& file, const std::string& begin, const std::string& end,
                      const std::string& generated, const std::string& what) {
  const std::string path = test::source_dir() + "/" + file;
  std::string doc = test::slurp(path);
  const size_t from = doc.find(begin), to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << file << " lacks: " << begin;
  ASSERT_NE(to, std::string::npos) << file << " lacks: " << end;
  const size_t body = from + begin.size();
  if (std::getenv("TPDE_WRITE_REFERENCE")) {
    doc.replace(body, to - body, generated);
    std::ofstream(path) << doc;
    return;
  }
  EXPECT_EQ(doc.substr(body, to - body), generated)
      << file << "'s " << what << " differ from host/apps/solve_flags.cpp's; TPDE_WRITE_REFERENCE=1 "
      << "tpde-tests --gtest_filter=OptionTable.* rewrites them";
}

}  // namespace

TEST(OptionTable, TheReferenceHoldsTheGeneratedTables) {
  expect_generated("docs/reference.md", kBegin, kEnd, cli::reference_tables(), "option tables");
}

// README's common options are the flags with a brief, generated alike (TPDE_WRITE_REFERENCE=1
// rewrites them too).
TEST(OptionTable, TheReadmeHoldsTheGeneratedCommonOptions) {
  const std::string table = cli::common_table();
  expect_generated("README.md", "<!-- common options: generated from host/apps/solve_flags.cpp -->\n",
                   "<!-- end of the common options -->\n", table, "common options");
  EXPECT_NE(table.find("`--photons COUNT`"), std::string::npos) << table;
  EXPECT_NE(table.find("`--sky R,G,B`, `--sun"), std::string::npos) << "--sun joins --sky's row: " << table;
}

TEST(OptionTable, EveryRangeReadsInItsHelpAndEveryFlagIsDocumented) {
  for (const auto& f : cli::solve_flags()) {
    EXPECT_EQ(f.range_or_null() != nullptr, f.help.find("{range}") != std::string::npos) << f.names;
    EXPECT_FALSE(f.help.empty()) << f.names;
    EXPECT_TRUE(f.setting.empty() || range_of(f.setting)) << f.names << ": no library range " << f.setting;
  }
  for (const auto& f : cli::render_flags())
    EXPECT_EQ(f.range_or_null() != nullptr, f.help.find("{range}") != std::string::npos) << f.names;
}

// The flags' readers run inside CLI11's parse, before it answers --help and --version: a bad
// value beside either still gets the help or the version.
TEST(OptionTable, HelpAndVersionWinOverABadValue) {
  const test::CliOutcome help = test::run_cli("--photons 0 --help");
  EXPECT_EQ(help.status, 0) << help.output;
  EXPECT_NE(help.output.find("--photons COUNT"), std::string::npos) << help.output;
  const test::CliOutcome version = test::run_cli("--device nowhere --version");
  EXPECT_EQ(version.status, 0) << version.output;
  EXPECT_NE(version.output.find("tpde-cl "), std::string::npos) << version.output;
  const test::CliOutcome render = test::run_cli("render --size 0x0 --help");
  EXPECT_EQ(render.status, 0) << render.output;
}
