#include "app/serve_token.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "app/command_registry.hpp"

namespace quadtune::app {
namespace {

// A token file is a line, not a document: reading stops here.
constexpr std::size_t kMaxTokenFileBytes = 64 * 1024;

std::string mode_octal(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

std::string read_token_file(const std::string& path) {
  const std::string flag = "--token-file = " + path;
  // The mode is checked on the file that is read (fstat of the open descriptor), so a file
  // swapped in between cannot pass the check in another's place.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    throw UsageError(flag + ": cannot read it: " + std::strerror(err) +
                     (err == ENOENT ? " (write the token on its first line, then chmod 600 it)" : ""));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw UsageError(flag + ": cannot read it: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw UsageError(flag + ": not a regular file");
  if ((st.st_mode & (S_IRGRP | S_IWGRP | S_IROTH | S_IWOTH)) != 0)
    throw UsageError(flag + ": readable or writable by group or others (mode " + mode_octal(st.st_mode) +
                     "), so other users could read or replace the token; make it yours alone: "
                     "chmod 600 " + path);
  std::string text;
  char buf[4096];
  while (text.size() < kMaxTokenFileBytes && text.find('\n') == std::string::npos) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw UsageError(flag + ": cannot read it: " + std::strerror(errno));
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  std::string token = text.substr(0, text.find('\n'));
  token.erase(token.find_last_not_of(" \t\r\v\f") + 1);
  if (token.empty())
    throw UsageError(flag + ": its first line is empty; write the token there (e.g. openssl rand "
                     "-hex 16 > FILE; chmod 600 FILE)");
  return token;
}

void check_length(const std::string& source, const std::string& token) {
  if (token.size() < kMinTokenLength)
    throw UsageError(source + ": must be at least " + std::to_string(kMinTokenLength) +
                     " characters (it is all that guards submit and cancel)");
}

}  // namespace

std::string resolve_serve_token(const TokenSources& s) {
  if (s.flag && s.file)
    throw UsageError("--token and --token-file: give one of them (prefer --token-file: a "
                     "command line is visible to other users in ps)");
  if (s.env && (s.flag || s.file))
    std::cerr << "quadtune serve: " << kTokenEnv << " is ignored: " << (s.flag ? "--token" : "--token-file")
              << " is given\n";
  if (s.file) {
    const std::string token = read_token_file(*s.file);
    check_length("--token-file = " + *s.file, token);
    return token;
  }
  if (s.flag) {
    check_length("--token", *s.flag);
    return *s.flag;
  }
  if (s.env) {
    check_length(kTokenEnv, *s.env);
    return *s.env;
  }
  return "";
}

}  // namespace quadtune::app
