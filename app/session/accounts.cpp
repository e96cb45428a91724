#include "session/accounts.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <tuple>

#include "assess/report.h"  // ParseDate

namespace app {

std::string DefaultPasswordsPath(const std::string& csv_path) { return csv_path + ".passwords"; }

sim::Status WritePrivateFile(const std::string& path, const std::string& text) {
  auto fail = [&](const std::string& why) {
    return sim::MakeError(sim::ErrorCode::Io, path + ": " + why);
  };
  // O_EXCL|O_NOFOLLOW: a file (or a link planted) there already is never written through
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0)
    return fail(errno == EEXIST ? "already exists (the one-time passwords go to a new file; move the old one away)"
                                : std::string("cannot create the file (") + std::strerror(errno) + ")");
  bool ok = ::fchmod(fd, 0600) == 0;  // whatever the umask
  for (size_t at = 0; ok && at < text.size();) {
    const ssize_t n = ::write(fd, text.data() + at, text.size() - at);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) at += static_cast<size_t>(n);
  }
  const std::string why = std::strerror(errno);
  ok = ok && ::fsync(fd) == 0;
  ok = ::close(fd) == 0 && ok;
  if (!ok) {
    ::unlink(path.c_str());
    return fail("cannot write the file (" + why + ")");
  }
  return sim::Ok{};
}

std::string OneTimePasswordsText(const std::vector<assess::OneTimePassword>& users, const std::string& what) {
  char when[32];
  const time_t t = time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", &tm);
  std::string s = "# IR Trainer one-time passwords: " + what + ", " + when + ".\n"
                  "# Each user logs in with theirs once and then must choose their own. Hand them out, then delete this file.\n";
  for (const auto& u : users) s += u.name + "\t" + u.password + "\n";
  return s;
}

sim::Status SetAuditDates(const std::string& from, const std::string& to, assess::AuditFilter* f) {
  for (auto [text, out, day] : {std::tuple{&from, &f->from_ms, int64_t{0}}, std::tuple{&to, &f->to_ms, int64_t{86'400'000}}}) {
    if (text->empty()) continue;
    auto d = assess::ParseDate(*text);
    if (!d) return d.error();
    *out = *d + day;
  }
  return sim::Ok{};
}

sim::Result<assess::UserImport> ImportUsersFile(assess::Store& store, const assess::Actor& admin, const std::string& csv_path,
                                                std::string passwords_path, bool create_cohorts,
                                                std::function<bool(int, int)> progress) {
  std::ifstream f(csv_path, std::ios::binary);
  if (!f) return sim::MakeError(sim::ErrorCode::NotFound, csv_path + ": cannot read the file (" + std::strerror(errno) + ")");
  // a users CSV is small (10000 users at most, about 1 MB): a file far larger is the wrong file
  f.seekg(0, std::ios::end);
  if (f.tellg() > 16 * 1024 * 1024)
    return sim::MakeError(sim::ErrorCode::InvalidArgument,
                          csv_path + ": " + std::to_string(static_cast<long long>(f.tellg())) +
                              " bytes is not a users CSV (at most 16 MB); nothing was imported");
  f.seekg(0);
  std::ostringstream text;
  text << f.rdbuf();
  if (passwords_path.empty()) passwords_path = DefaultPasswordsPath(csv_path);
  struct stat st;
  if (::lstat(passwords_path.c_str(), &st) == 0)
    return sim::MakeError(sim::ErrorCode::InvalidArgument,
                          passwords_path + ": already exists (the one-time passwords go to a new file); nothing was imported");
  assess::UserImportOptions o;
  o.create_cohorts = create_cohorts;
  o.source = csv_path;
  o.progress = std::move(progress);
  bool wrote = false;
  o.before_commit = [&](const std::vector<assess::OneTimePassword>& users) {
    auto w = WritePrivateFile(passwords_path, OneTimePasswordsText(users, "users imported from " + csv_path));
    wrote = w.ok();
    return w;
  };
  auto r = store.ImportUsers(admin, text.str(), o);
  // the file was written but the commit failed: those passwords belong to nobody
  if (!r && wrote) ::unlink(passwords_path.c_str());
  return r;
}

}  // namespace app
