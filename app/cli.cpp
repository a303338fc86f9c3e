// The only file that includes CLI11 (see app/cli.hpp).
#include "app/cli.hpp"

#include <algorithm>

#include <CLI/CLI.hpp>

#include "app/exit_codes.hpp"

namespace quadtune::app {

Option* Option::required() {
  opt_->required();
  return this;
}

Option* Option::capture_default_str() {
  opt_->capture_default_str();
  return this;
}

Option* Option::type_name(const std::string& name) {
  opt_->type_name(name);
  return this;
}

Option* Option::expected(int n) {
  opt_->expected(n);
  return this;
}

Option* Option::delimiter(char c) {
  opt_->delimiter(c);
  return this;
}

Option* Option::check_positive_number() {
  opt_->check(CLI::PositiveNumber);
  return this;
}

Option* Option::excludes(Option* other) {
  opt_->excludes(other->opt_);
  return this;
}

std::size_t Option::count() const { return opt_->count(); }

Command::Command(const std::string& description)
    : owned_(std::make_unique<CLI::App>(description)), app_(owned_.get()) {}

Command::Command(CLI::App* app) : app_(app) {}

Command::~Command() = default;

Command* Command::add_subcommand(const std::string& name, const std::string& description) {
  subcommands_.push_back(std::unique_ptr<Command>(new Command(app_->add_subcommand(name, description))));
  return subcommands_.back().get();
}

template <OptionValue T>
Option* Command::add_option(const std::string& name, T& value, const std::string& help) {
  options_.push_back(std::make_unique<Option>(app_->add_option(name, value, help)));
  return options_.back().get();
}

template Option* Command::add_option(const std::string&, std::string&, const std::string&);
template Option* Command::add_option(const std::string&, int&, const std::string&);
template Option* Command::add_option(const std::string&, long&, const std::string&);
template Option* Command::add_option(const std::string&, long long&, const std::string&);
template Option* Command::add_option(const std::string&, unsigned long&, const std::string&);
template Option* Command::add_option(const std::string&, unsigned long long&, const std::string&);
template Option* Command::add_option(const std::string&, double&, const std::string&);
template Option* Command::add_option(const std::string&, std::vector<std::string>&, const std::string&);
template Option* Command::add_option(const std::string&, std::vector<double>&, const std::string&);

Option* Command::add_flag(const std::string& name, bool& value, const std::string& help) {
  options_.push_back(std::make_unique<Option>(app_->add_flag(name, value, help)));
  return options_.back().get();
}

void Command::remove_option(const std::string& name) {
  CLI::Option* opt = app_->get_option(name);
  std::erase_if(options_, [opt](const std::unique_ptr<Option>& o) { return o->opt_ == opt; });
  app_->remove_option(opt);
}

void Command::footer(const std::string& text) { app_->footer(text); }

std::string Command::get_footer() const { return app_->get_footer(); }

void Command::group(const std::string& name) { app_->group(name); }

void Command::callback(std::function<void()> run) { app_->callback(std::move(run)); }

std::size_t Command::count(const std::string& name) const { return app_->count(name); }

std::vector<GivenOption> Command::given_options() const {
  std::vector<GivenOption> given;
  for (const CLI::Option* opt : app_->get_options())
    if (opt->count() > 0) given.push_back({opt->get_name(), opt->results()});
  return given;
}

void Command::set_version_flag(const std::string& flag, const std::string& version) {
  app_->set_version_flag(flag, version);
}

void Command::require_subcommand(int n) { app_->require_subcommand(n); }

std::vector<Command*> Command::subcommands() const {
  std::vector<Command*> subs;
  for (const auto& s : subcommands_) subs.push_back(s.get());
  return subs;
}

std::optional<int> Command::parse(int argc, const char* const* argv) {
  try {
    app_->parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_->exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_->exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_->exit(e);
  } catch (const CLI::ParseError& e) {
    app_->exit(e);  // CLI11's message; its own exit codes are not ours
    return exit_code(ExitCode::BadInput);
  }
  return std::nullopt;
}

}  // namespace quadtune::app
