#include "daemon/preflight/environment.hpp"

#include <arpa/inet.h>
#include <linux/can.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/statvfs.h>
#include <sys/timex.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <map>
#include <sstream>

namespace locomanip::preflight {

Environment Environment::Real() {
  Environment env;
  env.get_rlimit = [](int resource, struct rlimit* limit) {
    return ::getrlimit(static_cast<__rlimit_resource_t>(resource), limit);
  };
  env.clock_sync = QueryClockSync;
  env.free_bytes = StatvfsFreeBytes;
  env.interfaces = ListInterfaces;
  env.can_socket_errno = ProbeCanSocket;
  return env;
}

ClockSyncState QueryClockSync() {
  ClockSyncState s;
  struct timex tx {};
  tx.modes = 0;  // read only: needs no privilege
  const int state = ::adjtimex(&tx);
  if (state < 0) {
    s.error = errno;
    return s;
  }
  s.state = state;
  s.status = tx.status;
  s.maxerror_us = tx.maxerror;
  s.esterror_us = tx.esterror;
  return s;
}

bool StatvfsFreeBytes(const std::string& dir, uint64_t* bytes) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return false;
  *bytes = static_cast<uint64_t>(st.f_bavail) * static_cast<uint64_t>(st.f_frsize);
  return true;
}

std::vector<NetInterface> ListInterfaces() {
  std::vector<NetInterface> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  std::map<std::string, std::size_t> index;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_name == nullptr) continue;
    auto [it, added] = index.emplace(a->ifa_name, out.size());
    if (added) {
      NetInterface i;
      i.name = a->ifa_name;
      out.push_back(i);
    }
    NetInterface& i = out[it->second];
    i.up = i.up || (a->ifa_flags & IFF_UP) != 0;
    i.running = i.running || (a->ifa_flags & IFF_RUNNING) != 0;
    if (a->ifa_addr != nullptr && a->ifa_addr->sa_family == AF_INET) {
      NetInterface::Ipv4 v4;
      v4.address = ntohl(reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr.s_addr);
      if (a->ifa_netmask != nullptr) {
        const uint32_t mask = ntohl(reinterpret_cast<const sockaddr_in*>(a->ifa_netmask)->sin_addr.s_addr);
        v4.prefix = __builtin_popcount(mask);
      }
      i.ipv4.push_back(v4);
    }
  }
  ::freeifaddrs(list);
  return out;
}

int ProbeCanSocket() {
  const int fd = ::socket(AF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return errno;
  ::close(fd);
  return 0;
}

bool ReadTextFile(const std::string& path, std::string* text) {
  std::ifstream in(path);
  if (!in) return false;
  std::ostringstream content;
  content << in.rdbuf();
  *text = content.str();
  while (!text->empty() && (text->back() == '\n' || text->back() == ' ')) text->pop_back();
  return true;
}

bool ReadEffectiveCapabilities(const Environment& env, uint64_t* caps) {
  std::ifstream in(env.procfs_root + "/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("CapEff:", 0) != 0) continue;
    try {
      *caps = std::stoull(line.substr(7), nullptr, 16);
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }
  return false;
}

}  // namespace locomanip::preflight
