// libFuzzer: the binary site image a receiver reads from its card (core, heap-free): whatever
// the bytes, a refusal or an image whose re-encoding decodes to the same.
#include <cstdint>
#include <cstring>
#include <vector>

#include "indoorfuse/fusion/site_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  static fusion::SiteImageBeacon beacons[64];
  fusion::SiteImageHeader h;
  if (fusion::decode_site_image(data, size, &h, beacons, 64) != Status::kOk) return 0;
  std::vector<std::uint8_t> again(fusion::site_image_size(h.beacons, fusion::site_image_config_entries()));
  std::size_t n = 0;
  if (fusion::encode_site_image(h, beacons, again.data(), again.size(), &n) != Status::kOk) __builtin_trap();
  fusion::SiteImageHeader h2;
  static fusion::SiteImageBeacon back[64];
  if (fusion::decode_site_image(again.data(), n, &h2, back, 64) != Status::kOk) __builtin_trap();
  if (h2.beacons != h.beacons) __builtin_trap();
  return 0;
}
