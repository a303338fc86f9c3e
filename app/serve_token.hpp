#pragma once
// Where `quadtune serve` takes the token that allows submit and cancel
// (docs/service.md#safe-by-default). A command line is visible to every user of the machine in
// `ps`, so besides --token the token can come from a file only its owner can read
// (--token-file) or from the environment (QUADTUNE_TOKEN), which other users cannot read.
#include <cstddef>
#include <optional>
#include <string>

namespace quadtune::app {

/// Shorter tokens are refused: the token is all that guards submit and cancel.
constexpr std::size_t kMinTokenLength = 8;

/// The environment variable a token can come from.
constexpr const char* kTokenEnv = "QUADTUNE_TOKEN";

/// What the user gave; an unset member was not given.
struct TokenSources {
  std::optional<std::string> flag;  ///< --token's value
  std::optional<std::string> file;  ///< --token-file's path
  std::optional<std::string> env;   ///< QUADTUNE_TOKEN's value
};

/// The token, or "" when no source is given (a read-only dashboard). A flag beats the
/// environment (a notice says it is ignored), since a flag is typed for this one run while
/// the environment may be inherited; --token with --token-file is refused, since either
/// could be the one meant. Throws UsageError (exit 2) naming the source: both flags, a token
/// shorter than kMinTokenLength, and a token file that is missing, unreadable, not a regular
/// file, empty, or readable or writable by group or others (the message says `chmod 600`).
/// The file's token is its first line without trailing whitespace.
[[nodiscard]] std::string resolve_serve_token(const TokenSources& sources);

}  // namespace quadtune::app
