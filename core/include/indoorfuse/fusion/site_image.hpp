// A site and the engine's whole configuration as a small binary image that a receiver reads
// from its SD card at boot, without heap or a JSON parser. Written by `indoorfuse site --compile`.
//
// Layout, little-endian, IEEE-754 binary32 reals (docs/embedded.md):
//   header, 40 bytes: "IFSI", u16 version (1; 2 with walls; 3 with beacons' floors; 4 with
//     beacons' position priors; 5 with a radio map), u16 beacon count, u8 flags (bit 0: bounds,
//     bit 1: walls, bit 2: floors, bit 3: position priors, bit 4: radio map), u8 0, u16 config
//     entry count, u32 wall count (versions 2 to 5; 0 in version 1), 8 bytes 0, f32 min x,
//     min y, max x, max y
//   per beacon, 64 bytes: id (40 bytes, NUL-padded, NUL-terminated), f32 x, y, height,
//     RSSI(1 m), exponent, shadowing sigma
//   per wall (versions 2 and 3), 16 bytes: f32 x1, y1, x2, y2 (the receiver indexes them at
//     boot, wall_map.hpp)
//   with floors (version 3, or 4 with bit 2): one i8 per beacon, its floor, padded with 0 to a
//     multiple of 4
//   with position priors (version 4, or 5 with bit 3): one f32 per beacon,
//     BeaconInfo::position_sigma_m (below 0: the config's prior)
//   with a radio map (version 5, bit 4): f32 origin x, origin y, node spacing, u32 cols, rows,
//     fields (24 bytes); per beacon i32 map field (-1: its path-loss model) and f32 spread about
//     the map (8 bytes); then fields x rows x cols f32 values, field major, then row major
//     (radio_map.hpp)
//   per config entry, 16 bytes: u32 key (FNV-1a of the config-file name, config_visit.hpp),
//     u8 kind (0 real, 1 flag, 2 integer, 3 duration in us, 4 enumeration, 5 binary64 real),
//     u8 component, u16 0, u64 value (a real's binary32 or binary64 bits, or the integer)
//   u32 CRC-32 (IEEE 802.3) of every byte before it.
// Every member of the config is written; a reader starts from the preset of the entry "mode"
// and applies the entries it knows (an image from a newer host may hold keys it does not).
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/radio_map.hpp"
#include "indoorfuse/fusion/wall_map.hpp"

namespace indoorfuse::fusion {

constexpr std::size_t kSiteImageIdBytes = 40;
constexpr std::size_t kSiteImageHeaderBytes = 40;
constexpr std::size_t kSiteImageBeaconBytes = 64;
constexpr std::size_t kSiteImageWallBytes = 16;
constexpr std::uint16_t kSiteImageVersion = 1;       ///< Written when the site has no walls.
constexpr std::uint16_t kSiteImageVersionWalls = 2;  ///< Written when it has.
constexpr std::uint16_t kSiteImageVersionFloors = 3;  ///< Written when a beacon is off floor 0.
/// Written when a beacon declares its position prior (BeaconInfo::position_sigma_m >= 0).
constexpr std::uint16_t kSiteImageVersionPriors = 4;
constexpr std::uint16_t kSiteImageVersionRadioMap = 5;  ///< Written when the site has a radio map.
constexpr std::size_t kSiteImageMapHeaderBytes = 24;
constexpr std::size_t kSiteImageMapBeaconBytes = 8;

struct SiteImageBeacon {
  char id[kSiteImageIdBytes] = {};  ///< What the receiver matches adverts by (UUID or name).
  BeaconInfo info;
};

struct SiteImageHeader {
  std::size_t beacons = 0;
  std::size_t walls = 0;
  /// Beacons' floors in the image (a beacon not on floor 0): the site is multi-floor when they
  /// differ (BeaconInfo::floor of each decoded beacon).
  bool has_floors = false;
  bool has_bounds = false;
  bool has_radio_map = false;  ///< Decoding: the image held one (decode_site_image's `map`).
  Vec2 bounds_min_m;
  Vec2 bounds_max_m;
  LocalizerConfig config;             ///< The engine's settings (start position included).
  std::size_t unknown_entries = 0;    ///< Decoding: config entries this build does not know.
};

constexpr std::size_t kSiteImageEntryBytes = 16;

/// Config entries an image holds (every member of LocalizerConfig).
std::size_t site_image_config_entries();

/// Bytes of an image with `beacons` beacons, `entries` config entries, `walls` walls and,
/// when `floors`, the beacons' floors, when `priors`, their position priors, and a radio map of
/// `map_values` values (fields x rows x cols; 0: none).
constexpr std::size_t site_image_size(std::size_t beacons, std::size_t entries, std::size_t walls = 0,
                                      bool floors = false, bool priors = false, std::size_t map_values = 0) {
  return kSiteImageHeaderBytes + beacons * kSiteImageBeaconBytes + walls * kSiteImageWallBytes +
         (floors ? (beacons + 3) / 4 * 4 : 0) + (priors ? beacons * 4 : 0) +
         (map_values > 0 ? kSiteImageMapHeaderBytes + beacons * kSiteImageMapBeaconBytes + map_values * 4 : 0) +
         entries * kSiteImageEntryBytes + 4;
}

/// Bytes of the image encode_site_image writes for this header, these beacons (their floors and
/// priors decide the optional blocks) and `map` (null or empty: none).
std::size_t site_image_size_for(const SiteImageHeader& header, const SiteImageBeacon* beacons,
                                const RadioMap* map = nullptr);

/// CRC-32 (IEEE 802.3, reflected, as zlib computes it).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

/// Writes the image (header.config whole, header.walls walls from `walls`, the radio map `map`
/// with each beacon's BeaconInfo::map_field and map_sigma_db when it is not null or empty);
/// kCapacityExceeded when `capacity` is less than site_image_size_for(), kInvalidArgument for an
/// id without its terminating NUL, more than 65535 beacons, walls without their array, a map its
/// validate() refuses or a beacon's field outside it (or its spread not above 0),
/// kNonFiniteInput for a non-finite value.
[[nodiscard]] Status encode_site_image(const SiteImageHeader& header, const SiteImageBeacon* beacons,
                                       std::uint8_t* out, std::size_t capacity, std::size_t* written,
                                       const WallSegment* walls = nullptr, const RadioMap* map = nullptr);

/// Reads an image into `beacons` (room for `capacity`) and header->config. kInvalidArgument for
/// a wrong magic, version, length or CRC, or an id without its NUL; kCapacityExceeded for more
/// beacons than `capacity`; kNonFiniteInput / kInvalidConfig for values the engine could not
/// use (bounds not ordered, a path-loss model its validate() refuses, no or an unknown mode).
/// The config is not validated here: the caller checks it against its particle capacity.
/// Walls go to `walls` (room for `wall_capacity`): kCapacityExceeded for more. A radio map goes
/// to `map`, its values into `map_values` (room for `map_capacity`; `map` views them):
/// kCapacityExceeded for more, kInvalidArgument for a map or a beacon's field it cannot use.
[[nodiscard]] Status decode_site_image(const std::uint8_t* data, std::size_t size, SiteImageHeader* header,
                                       SiteImageBeacon* beacons, std::size_t capacity,
                                       WallSegment* walls = nullptr, std::size_t wall_capacity = 0,
                                       RadioMap* map = nullptr, Real* map_values = nullptr,
                                       std::size_t map_capacity = 0);

}  // namespace indoorfuse::fusion
