// `hdgltf`: a small launcher for `hdgltf-core` (the command-line host, beside it).
//
// It only sets one glibc tunable before the program and its ~260 shared libraries load:
// glibc.malloc.hugetlb=1 makes malloc advise transparent huge pages for the memory it maps,
// which a render fills at once (decoded images, mip chains, Mesa's texture storage and
// render targets). Page faults dominate a headless render on a VM otherwise: about 140,000
// 4 KiB faults for DamagedHelmet at 512x512. glibc reads tunables only at process start, so
// a process cannot turn this on for itself without loading every library twice.
//
// A tunable the user set already is kept; HDGLTF_HUGEPAGES=0 launches without it. Arguments,
// environment, exit status and signals pass through unchanged (exec, no child process).
// See docs/benchmarks.md#end-to-end-damagedhelmet-at-512512.
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <unistd.h>

int main(int argc, char** argv) {
  (void)argc;
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) {
    std::fprintf(stderr, "hdgltf: cannot locate the executable (/proc/self/exe): %s\n", std::strerror(errno));
    return 1;
  }
  self[n] = '\0';
  std::string target(self);
  target = target.substr(0, target.find_last_of('/') + 1) + "hdgltf-core";

  const char* opt = std::getenv("HDGLTF_HUGEPAGES");
  const bool wanted = !(opt && std::strcmp(opt, "0") == 0);
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (wanted && !(current && std::strstr(current, "glibc.malloc.hugetlb"))) {
    std::string tunables = current && *current ? std::string(current) + ":" : std::string();
    tunables += "glibc.malloc.hugetlb=1";
    setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
  }
  execv(target.c_str(), argv);
  std::fprintf(stderr, "hdgltf: cannot run %s: %s\n", target.c_str(), std::strerror(errno));
  return 1;
}
