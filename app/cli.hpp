#pragma once
// The command line's vocabulary for the commands: subcommands, options, flags, checks. Only
// app/cli.cpp includes CLI11, whose header-only parser costs seconds of compile time in every
// file that includes it; the commands see these thin handles instead. The handles forward to
// CLI11 one for one, so --help, CLI11's own messages and the parse rules are CLI11's.
#include <concepts>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace quadtune::app {

/// The value types an option can store into (each one instantiated in app/cli.cpp).
template <class T>
concept OptionValue =
    std::same_as<T, std::string> || std::same_as<T, int> || std::same_as<T, long> ||
    std::same_as<T, long long> || std::same_as<T, unsigned long> ||
    std::same_as<T, unsigned long long> || std::same_as<T, double> ||
    std::same_as<T, std::vector<std::string>> || std::same_as<T, std::vector<double>>;

/// One option or flag of a command; owned by its Command.
class Option {
 public:
  explicit Option(CLI::Option* opt) : opt_(opt) {}
  Option(const Option&) = delete;
  Option& operator=(const Option&) = delete;

  Option* required();
  /// --help shows the variable's value at the time the option was added.
  Option* capture_default_str();
  /// The placeholder --help shows for the value (e.g. "p2p|helix").
  Option* type_name(const std::string& name);
  /// Exactly `n` values per occurrence.
  Option* expected(int n);
  /// Also split each value at `c` ("paper,default").
  Option* delimiter(char c);
  /// Refuses a value that is not a number > 0 (CLI11's PositiveNumber).
  Option* check_positive_number();
  /// Refuses the command line when both this and `other` are given.
  Option* excludes(Option* other);

  /// How many values (a flag: how many times) the command line gave; 0: not given.
  [[nodiscard]] std::size_t count() const;

 private:
  friend class Command;
  CLI::Option* opt_;
};

/// An option the command line gave, as it was given (to print the command that repeats a run).
struct GivenOption {
  std::string name;                  ///< "--budget"; a positional's name, e.g. "job"
  std::vector<std::string> results;  ///< each value as typed, in order
};

/// The root command or one subcommand. Subcommands and options are owned by their parent, so
/// the pointers handed out live as long as the root.
class Command {
 public:
  /// The root: `description` heads `quadtune --help`.
  explicit Command(const std::string& description);
  ~Command();
  Command(const Command&) = delete;
  Command& operator=(const Command&) = delete;

  Command* add_subcommand(const std::string& name, const std::string& description);

  template <OptionValue T>
  Option* add_option(const std::string& name, T& value, const std::string& help);
  Option* add_flag(const std::string& name, bool& value, const std::string& help);
  /// Takes an option back (one a shared helper added that this command has no use for).
  void remove_option(const std::string& name);

  /// Text after the options in --help.
  void footer(const std::string& text);
  [[nodiscard]] std::string get_footer() const;
  /// The heading this command is listed under in its parent's --help; "" hides it.
  void group(const std::string& name);
  /// Runs once the command line has been parsed and checked, when this command was chosen.
  void callback(std::function<void()> run);

  /// How many times option `name` was given (see Option::count).
  [[nodiscard]] std::size_t count(const std::string& name) const;
  /// The options given, in the order they were added.
  [[nodiscard]] std::vector<GivenOption> given_options() const;

  // --- the root only ---
  void set_version_flag(const std::string& flag, const std::string& version);
  void require_subcommand(int n);
  [[nodiscard]] std::vector<Command*> subcommands() const;
  /// Parses argv and runs the chosen command's callback. Returns the exit code when the
  /// command line itself ended the process: 0 after --help or --version, 2 (bad input) after
  /// a command line CLI11 refused, with CLI11's message printed. Returns nothing when a
  /// callback ran; what a callback throws propagates.
  [[nodiscard]] std::optional<int> parse(int argc, const char* const* argv);

 private:
  explicit Command(CLI::App* app);

  std::unique_ptr<CLI::App> owned_;  ///< the root's; a subcommand's App belongs to its parent
  CLI::App* app_;
  std::vector<std::unique_ptr<Command>> subcommands_;
  std::vector<std::unique_ptr<Option>> options_;
};

}  // namespace quadtune::app
