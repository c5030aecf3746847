// The accepted range of each numeric setting: validate() checks Options against them, OptionError
// says them in words, and tpde-cl's --help and docs/reference.md print them from the same entry.
#pragma once
#include <string>

namespace tpde {

struct Range {
  const char* what = "a whole number";  // "a whole number", "a length", ...: the words before "from"
  double lo = 1, hi = 0x1p64;           // inclusive; a whole number's hi of 2^64 stands for 2^64 - 1
  const char* unit = "";                // "scene units", "degrees", ...: after the bounds
  const char* zero = nullptr;           // what 0 means, where 0 is accepted besides [lo, hi]: the default
  const char* top = nullptr;            // hi in words, where another setting bounds it
  const char* more = "";                // words after the range (a byte count's units)
  bool whole = true;                    // a count (64-bit), or a real number

  bool holds(double v) const { return (zero && v == 0) || (v >= lo && v <= hi); }
  // "must be 0 (off) or a length from 1e-18 to 1e18 scene units"; `with_zero` false leaves 0 out,
  // for a command line where the default is the flag left out. span() is the words after "must be".
  std::string words(bool with_zero = true) const { return "must be " + span(with_zero); }
  std::string span(bool with_zero = true) const;
};

// The range of a setting of Options by its field name ("photons"); nullptr for one without a
// numeric range (device, sky, up).
const Range* range_of(const std::string& setting);

// The side of a render in pixels (RenderOptions' width and height, tpde-cl's --size).
const Range& image_side();

// A bound as the error messages write it: whole numbers in full, others as %g without the
// exponent's plus and leading zeros (1e-18, 0.001, 1e9).
std::string bound_text(double v, bool whole);

}  // namespace tpde
