#pragma once
// The [airframe] table of a job file (docs/px4.md#airframes): the vehicle the px4 controller
// flies, as a preset and the keys that change it.
//
//   [airframe]
//   preset = "x500"        # required: every key not written comes from it
//   mass = 2.3             # any scalar of airframe_schema(), named as the struct's field
//   [[airframe.rotors]]    # optional: exactly four entries, replacing all of the preset's
//   position = [0.174, 0.174, -0.058]
//   spin = 1
//
// The preset is required rather than implied: a table that spells out a vehicle of its own
// and misses one key would otherwise fly that key of the x500 without a word.
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "core/px4/airframe.hpp"
#include "tuner/jobs/table_reader.hpp"

namespace quadtune {

/// The airframe of the table `t` found at `path`. Throws JobError
/// ("<origin>:<line>:<column>: <path>.<key> = <value>: must be ..."): a missing or unknown
/// preset, a key of the wrong type, an unknown key (listing the known ones), a rotor count other
/// than 4, and any violation of px4::airframe_schema(). `origin` names the file in messages; empty:
/// the path the table was parsed from, or "job" when it has none.
[[nodiscard]] px4::Airframe read_airframe_table(const toml::table& t, std::string_view path = "airframe",
                                                const std::string& origin = {});
/// The same, for a job reader that holds the table's reader (its path and origin).
[[nodiscard]] px4::Airframe read_airframe_table(TableReader& r);

/// `a` as an [airframe] table (at `path`) that reads back to `a`: `preset = "<preset>"` and then
/// every key, each with its unit and meaning as a comment, so that a user can paste it into a
/// job and edit it. `preset` should name a preset: the reader requires one.
[[nodiscard]] std::string airframe_table_toml(const px4::Airframe& a, std::string_view preset,
                                              std::string_view path = "airframe");

}  // namespace quadtune
