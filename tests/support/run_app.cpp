#include "support/run_app.h"

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace lsvdag::testing {
namespace {

std::string quote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::vector<std::string> listDir(const std::string& path) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(path.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

AppRun runApp(const std::string& exe, const std::vector<std::string>& args,
              const RunLimits& limits) {
  static int counter = 0;
  const char* tmp = std::getenv("TMPDIR");
  const std::string base = std::string(tmp && *tmp ? tmp : "/tmp") + "/lsvdag-app-" +
                           std::to_string(::getpid()) + "-" + std::to_string(counter++);
  std::string cmd;
  for (const std::string& e : limits.environment) cmd += "export " + quote(e) + "; ";
  cmd += "exec " + quote(exe);
  for (const std::string& a : args) cmd += " " + quote(a);
  cmd += " >" + quote(base + ".out") + " 2>" + quote(base + ".err") + " </dev/null";
  // The limits apply to the captured output too (a few lines).
  std::string prefix;
  if (limits.fileSizeKiB != 0) prefix += "ulimit -f " + std::to_string(limits.fileSizeKiB) + "; ";
  if (limits.addressSpaceKiB != 0) {
    prefix += "ulimit -v " + std::to_string(limits.addressSpaceKiB) + "; ";
  }
  if (!prefix.empty()) cmd = prefix + cmd;
  const int status = std::system(cmd.c_str());
  AppRun r;
  if (status != -1 && WIFEXITED(status)) r.exitCode = WEXITSTATUS(status);
  r.out = readBytes(base + ".out");
  r.err = readBytes(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

}  // namespace lsvdag::testing
