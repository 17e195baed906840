#include "indoorfuse/fusion/site_image.hpp"

#include <cmath>
#include <cstring>

#include "indoorfuse/fusion/config_visit.hpp"

namespace indoorfuse::fusion {
namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, Real v) {
  const float f = static_cast<float>(v);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, 4);
  put_u32(p, bits);
}
std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
Real get_f32(const std::uint8_t* p) {
  const std::uint32_t bits = get_u32(p);
  float f = 0;
  std::memcpy(&f, &bits, 4);
  return static_cast<Real>(f);
}
bool finite(Real v) { return std::isfinite(static_cast<double>(v)); }
void put_u64(std::uint8_t* p, std::uint64_t v) {
  put_u32(p, static_cast<std::uint32_t>(v));
  put_u32(p + 4, static_cast<std::uint32_t>(v >> 32));
}
std::uint64_t get_u64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(get_u32(p)) | (static_cast<std::uint64_t>(get_u32(p + 4)) << 32);
}
std::uint32_t fnv1a(const char* s) {
  std::uint32_t h = 2166136261u;
  for (; *s; ++s) h = (h ^ static_cast<unsigned char>(*s)) * 16777619u;
  return h;
}
std::uint32_t real_bits(Real v) {
  const float f = static_cast<float>(v);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, 4);
  return bits;
}
Real from_bits(std::uint64_t v) {
  const auto bits = static_cast<std::uint32_t>(v);
  float f = 0;
  std::memcpy(&f, &bits, 4);
  return static_cast<Real>(f);
}

enum Kind : std::uint8_t { kReal = 0, kFlag = 1, kInteger = 2, kDuration = 3, kEnum = 4, kReal64 = 5 };

std::uint64_t double_bits(double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  return bits;
}
double double_from_bits(std::uint64_t bits) {
  double v = 0;
  std::memcpy(&v, &bits, 8);
  return v;
}

/// Counts the config's entries.
struct Counter {
  std::size_t n = 0;
  template <class T>
  void real(const char*, int, T&) { ++n; }
  template <class T>
  void real64(const char*, int, T&) { ++n; }
  template <class T>
  void flag(const char*, int, T&) { ++n; }
  template <class T>
  void integer(const char*, int, T&) { ++n; }
  template <class T>
  void duration(const char*, int, T&) { ++n; }
  template <class T>
  void enumeration(const char*, int, T&) { ++n; }
};

/// Writes each member as an entry.
struct Writer {
  std::uint8_t* p;
  void entry(const char* name, int index, Kind kind, std::uint64_t value) {
    put_u32(p, fnv1a(name));
    p[4] = kind;
    p[5] = static_cast<std::uint8_t>(index);
    p[6] = p[7] = 0;
    put_u64(p + 8, value);
    p += kSiteImageEntryBytes;
  }
  void real(const char* name, int index, Real& v) { entry(name, index, kReal, real_bits(v)); }
  void real64(const char* name, int index, double& v) { entry(name, index, kReal64, double_bits(v)); }
  void flag(const char* name, int index, bool& v) { entry(name, index, kFlag, v ? 1 : 0); }
  template <class I>
  void integer(const char* name, int index, I& v) {
    entry(name, index, kInteger, static_cast<std::uint64_t>(static_cast<std::int64_t>(v)));
  }
  void duration(const char* name, int index, Duration& v) {
    entry(name, index, kDuration, static_cast<std::uint64_t>(v.us()));
  }
  template <class E>
  void enumeration(const char* name, int index, E& v) {
    entry(name, index, kEnum, static_cast<std::uint64_t>(static_cast<unsigned char>(v)));
  }
};

/// Applies the entries it finds for each member; counts the entries used.
struct Reader {
  const std::uint8_t* entries;
  std::size_t count;
  std::size_t used = 0;
  bool find(const char* name, int index, Kind kind, std::uint64_t* value) const {
    const std::uint32_t key = fnv1a(name);
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t* e = entries + i * kSiteImageEntryBytes;
      if (get_u32(e) == key && e[4] == kind && e[5] == index) {
        *value = get_u64(e + 8);
        return true;
      }
    }
    return false;
  }
  void real(const char* name, int index, Real& v) {
    std::uint64_t x = 0;
    if (find(name, index, kReal, &x)) v = from_bits(x), ++used;
  }
  void real64(const char* name, int index, double& v) {
    std::uint64_t x = 0;
    if (find(name, index, kReal64, &x)) v = double_from_bits(x), ++used;
  }
  void flag(const char* name, int index, bool& v) {
    std::uint64_t x = 0;
    if (find(name, index, kFlag, &x)) v = x != 0, ++used;
  }
  template <class I>
  void integer(const char* name, int index, I& v) {
    std::uint64_t x = 0;
    if (find(name, index, kInteger, &x)) v = static_cast<I>(static_cast<std::int64_t>(x)), ++used;
  }
  void duration(const char* name, int index, Duration& v) {
    std::uint64_t x = 0;
    if (find(name, index, kDuration, &x)) v = Duration::from_us(static_cast<std::int64_t>(x)), ++used;
  }
  template <class E>
  void enumeration(const char* name, int index, E& v) {
    std::uint64_t x = 0;
    if (find(name, index, kEnum, &x)) v = static_cast<E>(static_cast<unsigned char>(x)), ++used;
  }
};
bool id_terminated(const char* id) { return std::memchr(id, '\0', kSiteImageIdBytes) != nullptr; }

}  // namespace

std::size_t site_image_config_entries() {
  Counter c;
  LocalizerConfig config;
  visit_config(config, c);
  return c.n;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

namespace {
/// Whether the beacons need the floors block (a beacon off floor 0) and the priors block (a
/// beacon declaring its position prior).
void optional_blocks(const SiteImageBeacon* beacons, std::size_t n, bool* floors, bool* priors) {
  *floors = false;
  *priors = false;
  for (std::size_t i = 0; beacons != nullptr && i < n; ++i) {
    *floors = *floors || beacons[i].info.floor != 0;
    *priors = *priors || beacons[i].info.position_sigma_m >= 0;
  }
}

/// The values a radio map holds (0: none).
std::size_t map_values_of(const RadioMap* map) {
  return map != nullptr && !map->empty() ? map->fields * map->rows * map->cols : 0;
}
}  // namespace

std::size_t site_image_size_for(const SiteImageHeader& h, const SiteImageBeacon* beacons, const RadioMap* map) {
  bool floors = false, priors = false;
  optional_blocks(beacons, h.beacons, &floors, &priors);
  return site_image_size(h.beacons, site_image_config_entries(), h.walls, floors, priors, map_values_of(map));
}

Status encode_site_image(const SiteImageHeader& h, const SiteImageBeacon* beacons, std::uint8_t* out,
                         std::size_t capacity, std::size_t* written, const WallSegment* walls, const RadioMap* map) {
  if (h.beacons > 0xFFFF || (h.beacons > 0 && !beacons) || !out || !written) return Status::kInvalidArgument;
  if (h.walls > 0xFFFFFFFFu || (h.walls > 0 && !walls)) return Status::kInvalidArgument;
  const std::size_t entries = site_image_config_entries();
  const std::size_t map_values = map_values_of(map);
  if (map_values > 0 && (map->validate() != Status::kOk || map->cols > 0xFFFFFFFFu || map->rows > 0xFFFFFFFFu ||
                         map->fields > static_cast<std::size_t>(kMaxRadioMapField) + 1)) {
    return Status::kInvalidArgument;
  }
  for (std::size_t i = 0; i < h.beacons; ++i) {
    const BeaconInfo& b = beacons[i].info;
    if (b.floor < -128 || b.floor > 127) return Status::kInvalidArgument;
    if (!finite(b.position_sigma_m)) return Status::kNonFiniteInput;
    if (map_values > 0 && b.map_field >= 0 &&
        (static_cast<std::size_t>(b.map_field) >= map->fields || !finite(b.map_sigma_db) || !(b.map_sigma_db > 0))) {
      return Status::kInvalidArgument;
    }
  }
  bool floors = false, priors = false;
  optional_blocks(beacons, h.beacons, &floors, &priors);
  const std::size_t size = site_image_size(h.beacons, entries, h.walls, floors, priors, map_values);
  if (capacity < size) return Status::kCapacityExceeded;
  if (!finite(h.bounds_min_m.x) || !finite(h.bounds_min_m.y) || !finite(h.bounds_max_m.x) || !finite(h.bounds_max_m.y)) {
    return Status::kNonFiniteInput;
  }
  std::memset(out, 0, size);
  std::memcpy(out, "IFSI", 4);
  // The oldest version that holds the site, so that older readers read what they can: 1 without
  // walls, floors, priors or a radio map; 2 with walls; 3 with floors; 4 with priors; 5 with a
  // radio map.
  put_u16(out + 4, map_values > 0 ? kSiteImageVersionRadioMap
                   : priors       ? kSiteImageVersionPriors
                   : floors       ? kSiteImageVersionFloors
                   : h.walls > 0  ? kSiteImageVersionWalls
                                  : kSiteImageVersion);
  put_u16(out + 6, static_cast<std::uint16_t>(h.beacons));
  out[8] = static_cast<std::uint8_t>((h.has_bounds ? 1 : 0) | (h.walls > 0 ? 2 : 0) | (floors ? 4 : 0) |
                                     (priors ? 8 : 0) | (map_values > 0 ? 16 : 0));
  put_u16(out + 10, static_cast<std::uint16_t>(entries));
  put_u32(out + 12, static_cast<std::uint32_t>(h.walls));
  put_f32(out + 24, h.bounds_min_m.x);
  put_f32(out + 28, h.bounds_min_m.y);
  put_f32(out + 32, h.bounds_max_m.x);
  put_f32(out + 36, h.bounds_max_m.y);
  for (std::size_t i = 0; i < h.beacons; ++i) {
    const SiteImageBeacon& b = beacons[i];
    if (!id_terminated(b.id)) return Status::kInvalidArgument;
    const Real v[6] = {b.info.position_m.x, b.info.position_m.y, b.info.height_m,
                       b.info.model.rssi_at_1m_dbm, b.info.model.exponent, b.info.model.shadowing_sigma_db};
    std::uint8_t* p = out + kSiteImageHeaderBytes + i * kSiteImageBeaconBytes;
    std::memcpy(p, b.id, kSiteImageIdBytes);
    for (int k = 0; k < 6; ++k) {
      if (!finite(v[k])) return Status::kNonFiniteInput;
      put_f32(p + kSiteImageIdBytes + 4 * k, v[k]);
    }
  }
  std::uint8_t* const wall_bytes = out + kSiteImageHeaderBytes + h.beacons * kSiteImageBeaconBytes;
  for (std::size_t i = 0; i < h.walls; ++i) {
    const Real v[4] = {walls[i].a_m.x, walls[i].a_m.y, walls[i].b_m.x, walls[i].b_m.y};
    for (int k = 0; k < 4; ++k) {
      if (!finite(v[k])) return Status::kNonFiniteInput;
      put_f32(wall_bytes + i * kSiteImageWallBytes + 4 * k, v[k]);
    }
  }
  std::uint8_t* const floor_bytes = wall_bytes + h.walls * kSiteImageWallBytes;
  for (std::size_t i = 0; floors && i < h.beacons; ++i) {
    floor_bytes[i] = static_cast<std::uint8_t>(static_cast<std::int8_t>(beacons[i].info.floor));
  }
  std::uint8_t* const prior_bytes = floor_bytes + (floors ? (h.beacons + 3) / 4 * 4 : 0);
  for (std::size_t i = 0; priors && i < h.beacons; ++i) {
    // Below 0 all mean "the config's": written as -1.
    const Real sigma = beacons[i].info.position_sigma_m;
    put_f32(prior_bytes + 4 * i, sigma >= 0 ? sigma : Real(-1));
  }
  std::uint8_t* const map_bytes = prior_bytes + (priors ? h.beacons * 4 : 0);
  if (map_values > 0) {
    if (!finite(map->origin_m.x) || !finite(map->origin_m.y)) return Status::kNonFiniteInput;
    put_f32(map_bytes, map->origin_m.x);
    put_f32(map_bytes + 4, map->origin_m.y);
    put_f32(map_bytes + 8, map->cell_m);
    put_u32(map_bytes + 12, map->cols);
    put_u32(map_bytes + 16, map->rows);
    put_u32(map_bytes + 20, static_cast<std::uint32_t>(map->fields));
    std::uint8_t* const per_beacon = map_bytes + kSiteImageMapHeaderBytes;
    for (std::size_t i = 0; i < h.beacons; ++i) {
      const BeaconInfo& b = beacons[i].info;
      const std::int32_t field = b.map_field >= 0 ? b.map_field : -1;
      put_u32(per_beacon + kSiteImageMapBeaconBytes * i, static_cast<std::uint32_t>(field));
      put_f32(per_beacon + kSiteImageMapBeaconBytes * i + 4, field >= 0 ? b.map_sigma_db : Real(0));
    }
    std::uint8_t* const values = per_beacon + kSiteImageMapBeaconBytes * h.beacons;
    for (std::size_t k = 0; k < map_values; ++k) put_f32(values + 4 * k, map->mean_dbm[k]);
  }
  Writer w{map_bytes + (map_values > 0 ? kSiteImageMapHeaderBytes + kSiteImageMapBeaconBytes * h.beacons +
                                             4 * map_values
                                       : 0)};
  LocalizerConfig config = h.config;
  visit_config(config, w);
  put_u32(out + size - 4, crc32(out, size - 4));
  *written = size;
  return Status::kOk;
}

Status decode_site_image(const std::uint8_t* data, std::size_t size, SiteImageHeader* h, SiteImageBeacon* beacons,
                         std::size_t capacity, WallSegment* walls, std::size_t wall_capacity, RadioMap* map,
                         Real* map_values, std::size_t map_capacity) {
  if (!data || !h || size < site_image_size(0, 0) || std::memcmp(data, "IFSI", 4) != 0) return Status::kInvalidArgument;
  const std::uint16_t version = get_u16(data + 4);
  if (version < kSiteImageVersion || version > kSiteImageVersionRadioMap) return Status::kInvalidArgument;
  const std::size_t n = get_u16(data + 6);
  const std::size_t entries = get_u16(data + 10);
  const std::size_t n_walls = version >= kSiteImageVersionWalls ? get_u32(data + 12) : 0;
  const bool floors = (data[8] & 4) != 0;
  const bool priors = (data[8] & 8) != 0;
  const bool mapped = (data[8] & 16) != 0;
  if ((data[8] & 0xE0) != 0) return Status::kInvalidArgument;
  if (((data[8] & 2) != 0) != (n_walls > 0)) return Status::kInvalidArgument;
  // Each version is the oldest that holds what its flags say (as encode writes it).
  if (mapped != (version == kSiteImageVersionRadioMap)) return Status::kInvalidArgument;
  if (!mapped && priors != (version == kSiteImageVersionPriors)) return Status::kInvalidArgument;
  if (!mapped && !priors && floors != (version == kSiteImageVersionFloors)) return Status::kInvalidArgument;
  // The radio map's header sits after the floors and priors: its value count sets the size.
  const std::size_t map_at = kSiteImageHeaderBytes + n * kSiteImageBeaconBytes;
  std::size_t map_values_n = 0;
  std::uint32_t map_cols = 0, map_rows = 0, map_fields = 0;
  if (n_walls > (size / kSiteImageWallBytes)) return Status::kInvalidArgument;
  const std::size_t map_header = map_at + n_walls * kSiteImageWallBytes + (floors ? (n + 3) / 4 * 4 : 0) +
                                 (priors ? n * 4 : 0);
  if (mapped) {
    if (map_header + kSiteImageMapHeaderBytes > size) return Status::kInvalidArgument;
    map_cols = get_u32(data + map_header + 12);
    map_rows = get_u32(data + map_header + 16);
    map_fields = get_u32(data + map_header + 20);
    const std::uint64_t values = static_cast<std::uint64_t>(map_cols) * map_rows * map_fields;
    if (values == 0 || values > size / 4) return Status::kInvalidArgument;
    map_values_n = static_cast<std::size_t>(values);
  }
  if (size != site_image_size(n, entries, n_walls, floors, priors, map_values_n)) return Status::kInvalidArgument;
  if (crc32(data, size - 4) != get_u32(data + size - 4)) return Status::kInvalidArgument;
  if (n > capacity || (n > 0 && !beacons)) return Status::kCapacityExceeded;
  if (n_walls > wall_capacity || (n_walls > 0 && !walls)) return Status::kCapacityExceeded;
  if (map_values_n > map_capacity || (map_values_n > 0 && (!map || !map_values))) return Status::kCapacityExceeded;
  SiteImageHeader out;
  out.beacons = n;
  out.walls = n_walls;
  out.has_bounds = (data[8] & 1) != 0;
  out.has_floors = floors;
  const std::uint8_t* const wall_bytes = data + kSiteImageHeaderBytes + n * kSiteImageBeaconBytes;
  const std::uint8_t* const floor_bytes = wall_bytes + n_walls * kSiteImageWallBytes;
  // The config: the preset of its mode, then every entry this build knows.
  const std::uint8_t* const prior_bytes = floor_bytes + (floors ? (n + 3) / 4 * 4 : 0);
  const std::uint8_t* const map_bytes = prior_bytes + (priors ? n * 4 : 0);
  const std::uint8_t* const map_per_beacon = map_bytes + kSiteImageMapHeaderBytes;
  RadioMap decoded_map;
  if (mapped) {
    decoded_map.origin_m = {get_f32(map_bytes), get_f32(map_bytes + 4)};
    decoded_map.cell_m = get_f32(map_bytes + 8);
    decoded_map.cols = map_cols;
    decoded_map.rows = map_rows;
    decoded_map.fields = map_fields;
    const std::uint8_t* const values = map_per_beacon + kSiteImageMapBeaconBytes * n;
    for (std::size_t k = 0; k < map_values_n; ++k) map_values[k] = get_f32(values + 4 * k);
    decoded_map.mean_dbm = Span<const Real>(map_values, map_values_n);
    if (decoded_map.validate() != Status::kOk) return Status::kInvalidArgument;
  }
  out.has_radio_map = mapped;
  Reader r{map_bytes + (mapped ? kSiteImageMapHeaderBytes + kSiteImageMapBeaconBytes * n + 4 * map_values_n : 0),
           entries};
  std::uint64_t mode = 0;
  if (!r.find("mode", 0, kEnum, &mode) || mode > static_cast<std::uint64_t>(Mode::kBest)) return Status::kInvalidConfig;
  out.config = LocalizerConfig::preset(static_cast<Mode>(mode));
  visit_config(out.config, r);
  out.unknown_entries = entries - r.used;
  out.bounds_min_m = {get_f32(data + 24), get_f32(data + 28)};
  out.bounds_max_m = {get_f32(data + 32), get_f32(data + 36)};
  if (!finite(out.bounds_min_m.x) || !finite(out.bounds_min_m.y) || !finite(out.bounds_max_m.x) ||
      !finite(out.bounds_max_m.y)) {
    return Status::kNonFiniteInput;
  }
  if (out.has_bounds && !(out.bounds_max_m.x > out.bounds_min_m.x && out.bounds_max_m.y > out.bounds_min_m.y)) {
    return Status::kInvalidConfig;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + kSiteImageHeaderBytes + i * kSiteImageBeaconBytes;
    SiteImageBeacon b;
    std::memcpy(b.id, p, kSiteImageIdBytes);
    if (!id_terminated(b.id) || b.id[0] == '\0') return Status::kInvalidArgument;
    Real v[6];
    for (int k = 0; k < 6; ++k) {
      v[k] = get_f32(p + kSiteImageIdBytes + 4 * k);
      if (!finite(v[k])) return Status::kNonFiniteInput;
    }
    b.info.position_m = {v[0], v[1]};
    b.info.height_m = v[2];
    b.info.model = {v[3], v[4], v[5]};
    b.info.floor = floors ? static_cast<std::int8_t>(floor_bytes[i]) : 0;
    if (priors) {
      b.info.position_sigma_m = get_f32(prior_bytes + 4 * i);
      if (!finite(b.info.position_sigma_m)) return Status::kNonFiniteInput;
    }
    if (mapped) {
      const auto field = static_cast<std::int32_t>(get_u32(map_per_beacon + kSiteImageMapBeaconBytes * i));
      const Real sigma = get_f32(map_per_beacon + kSiteImageMapBeaconBytes * i + 4);
      if (field < -1 || (field >= 0 && (static_cast<std::uint32_t>(field) >= map_fields || !finite(sigma) ||
                                        !(sigma > 0)))) {
        return Status::kInvalidArgument;
      }
      b.info.map_field = field;
      b.info.map_sigma_db = field >= 0 ? sigma : Real(0);
    }
    if (b.info.model.validate() != Status::kOk) return Status::kInvalidConfig;
    beacons[i] = b;
  }
  for (std::size_t i = 0; i < n_walls; ++i) {
    Real v[4];
    for (int k = 0; k < 4; ++k) {
      v[k] = get_f32(wall_bytes + i * kSiteImageWallBytes + 4 * k);
      if (!finite(v[k])) return Status::kNonFiniteInput;
    }
    walls[i] = {{v[0], v[1]}, {v[2], v[3]}};
  }
  if (mapped) *map = decoded_map;
  *h = out;
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
