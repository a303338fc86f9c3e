#pragma once
// QGroundControl .params files in and out (docs/px4.md#parameters): the file a ground station
// saves from a vehicle is read onto PX4's defaults, and tuned gains are written back in the
// same layout (to load in QGroundControl) or as `param set` lines (to paste into PX4's shell).
//
// Layout, as QGroundControl writes it (ParameterManager::writeParametersToStream):
//   # Onboard parameters for Vehicle 1
//   #
//   # Stack: PX4 Pro
//   # Vehicle: Multi-Rotor
//   # Version: 1.16.2
//   # Git Revision: 54f0455ffcd75553
//   #
//   # Vehicle-Id Component-Id Name Value Type
//   1<TAB>1<TAB>MC_ROLLRATE_P<TAB>0.15<TAB>9
// Rows are `sysid compid NAME VALUE TYPE`, tab-separated (a row without a tab may use spaces);
// TYPE is the MAVLink MAV_PARAM_TYPE code. PX4 has only 6 (INT32) and 9 (REAL32), but files
// from other tools carry the other codes (ArduPilot's 2 INT8 and 4 INT16, mavlogdump's 9 for
// everything), so the reader takes 1..8 as integer kinds and 9..10 as real kinds.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/px4/parameters.hpp"

namespace quadtune::px4 {

/// A file that cannot be read as a PX4 parameter file. The message is
/// "<file>:<line>: <what>, expected <what>" (or "<file>: ..." for the file as a whole).
class ParamsFileError : public std::runtime_error {
 public:
  ParamsFileError(const std::string& message, std::string file, int line)
      : std::runtime_error(message), file_(std::move(file)), line_(line) {}
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }  ///< 1-based; 0 for the file as a whole

 private:
  std::string file_;
  int line_;
};

struct ParamsFile {
  std::string name;                   ///< as messages name the file (its path, or a display name)
  ParamSet params;                    ///< the rows of known parameters, a later row over an earlier one
  int params_set = 0;                 ///< rows that set a known parameter
  std::vector<std::string> unknown;   ///< names quadtune does not read, each once, in file order
  std::vector<std::string> warnings;  ///< "<file>:<line>: ..." sentences the caller should show
  int sysid = 1;                      ///< Vehicle-Id of the first row
  int compid = 1;                     ///< Component-Id of the first row
  std::optional<std::string> version; ///< the "# Version:" header's version, when there is one
};

/// Reads a .params file; throws ParamsFileError (also when it cannot be opened).
[[nodiscard]] ParamsFile read_params_file(const std::filesystem::path& path);
/// The same for text in memory; `display_name` stands for the file in messages.
[[nodiscard]] ParamsFile read_params_text(std::string_view text, std::string_view display_name);

/// The PX4 version whose parameters the table holds, as the header of a written file gives it.
inline constexpr std::string_view kPx4Version = "1.16.2";

/// Writes QGroundControl's header (then `header_comments`, each as a "# " line), and one row
/// per name (sorted, each once) with the set value or PX4's default: REAL32 values as the
/// shortest text that reads back to the same float32 (param_value_text; a whole number gets
/// ".0", so the column shows the kind), with type 9; INT32 values with type 6. Throws
/// std::invalid_argument for a name the table does not hold or an id outside 0..255.
void write_params_file(std::ostream& out, const ParamSet& params, const std::vector<std::string>& names,
                       int sysid = 1, int compid = 1, const std::vector<std::string>& header_comments = {});

/// `param set NAME VALUE` lines for PX4's shell (the MAVLink console), sorted, with the same
/// value text as write_params_file. PX4 saves each value as it is set.
void write_px4_shell(std::ostream& out, const ParamSet& params, const std::vector<std::string>& names);

}  // namespace quadtune::px4
