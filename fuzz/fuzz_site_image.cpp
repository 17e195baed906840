// libFuzzer: the binary site image a receiver reads from its card (core, heap-free): whatever
// the bytes, a refusal or an image whose re-encoding decodes to the same.
#include <cstdint>
#include <cstring>
#include <vector>

#include "indoorfuse/fusion/site_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  static fusion::SiteImageBeacon beacons[64];
  static fusion::WallSegment walls[256];
  fusion::SiteImageHeader h;
  if (fusion::decode_site_image(data, size, &h, beacons, 64, walls, 256) != Status::kOk) return 0;
  std::vector<std::uint8_t> again(
      fusion::site_image_size(h.beacons, fusion::site_image_config_entries(), h.walls, h.has_floors));
  std::size_t n = 0;
  if (fusion::encode_site_image(h, beacons, again.data(), again.size(), &n, walls) != Status::kOk) __builtin_trap();
  fusion::SiteImageHeader h2;
  static fusion::SiteImageBeacon back[64];
  static fusion::WallSegment back_walls[256];
  if (fusion::decode_site_image(again.data(), n, &h2, back, 64, back_walls, 256) != Status::kOk) __builtin_trap();
  if (h2.beacons != h.beacons || h2.walls != h.walls || h2.has_floors != h.has_floors) __builtin_trap();
  for (std::size_t i = 0; i < h.beacons; ++i) {
    if (back[i].info.floor != beacons[i].info.floor) __builtin_trap();
  }
  for (std::size_t i = 0; i < h.walls; ++i) {
    if (std::memcmp(&walls[i], &back_walls[i], sizeof walls[i]) != 0) __builtin_trap();
  }
  return 0;
}
