// A site and the engine's basic settings as a small binary image that a receiver reads from its
// SD card at boot, without heap or a JSON parser. Written by `indoorfuse site --compile`.
//
// Layout, little-endian, IEEE-754 binary32 reals (docs/embedded.md):
//   header, 40 bytes: "IFSI", u16 version (1), u16 beacon count, u8 flags (bit 0: bounds),
//     u8 mode (fusion::Mode), u16 0, u32 particles, u32 seed low, u32 seed high,
//     f32 min x, min y, max x, max y
//   per beacon, 64 bytes: id (40 bytes, NUL-padded, NUL-terminated), f32 x, y, height,
//     RSSI(1 m), exponent, shadowing sigma
//   u32 CRC-32 (IEEE 802.3) of every byte before it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::fusion {

constexpr std::size_t kSiteImageIdBytes = 40;
constexpr std::size_t kSiteImageHeaderBytes = 40;
constexpr std::size_t kSiteImageBeaconBytes = 64;
constexpr std::uint16_t kSiteImageVersion = 1;

struct SiteImageBeacon {
  char id[kSiteImageIdBytes] = {};  ///< What the receiver matches adverts by (UUID or name).
  BeaconInfo info;
};

struct SiteImageHeader {
  std::size_t beacons = 0;
  bool has_bounds = false;
  Vec2 bounds_min_m;
  Vec2 bounds_max_m;
  Mode mode = Mode::kBest;
  std::uint32_t particles = 0;
  std::uint64_t seed = 0;
};

/// Bytes of an image with `beacons` beacons.
constexpr std::size_t site_image_size(std::size_t beacons) {
  return kSiteImageHeaderBytes + beacons * kSiteImageBeaconBytes + 4;
}

/// CRC-32 (IEEE 802.3, reflected, as zlib computes it).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

/// Writes the image; kCapacityExceeded when `capacity` < site_image_size(header.beacons),
/// kInvalidArgument for an id without its terminating NUL or more than 65535 beacons,
/// kNonFiniteInput for a non-finite value.
[[nodiscard]] Status encode_site_image(const SiteImageHeader& header, const SiteImageBeacon* beacons,
                                       std::uint8_t* out, std::size_t capacity, std::size_t* written);

/// Reads an image into `beacons` (room for `capacity`). kInvalidArgument for a wrong magic,
/// version, length or CRC, or an id without its NUL; kCapacityExceeded for more beacons than
/// `capacity`; kNonFiniteInput / kInvalidConfig for values the engine could not use (bounds
/// not ordered, a path-loss model its validate() refuses, an unknown mode).
[[nodiscard]] Status decode_site_image(const std::uint8_t* data, std::size_t size, SiteImageHeader* header,
                                       SiteImageBeacon* beacons, std::size_t capacity);

}  // namespace indoorfuse::fusion
