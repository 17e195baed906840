#include "indoorfuse/fusion/site_image.hpp"

#include <cmath>
#include <cstring>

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
bool id_terminated(const char* id) { return std::memchr(id, '\0', kSiteImageIdBytes) != nullptr; }

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

Status encode_site_image(const SiteImageHeader& h, const SiteImageBeacon* beacons, std::uint8_t* out,
                         std::size_t capacity, std::size_t* written) {
  if (h.beacons > 0xFFFF || (h.beacons > 0 && !beacons) || !out || !written) return Status::kInvalidArgument;
  const std::size_t size = site_image_size(h.beacons);
  if (capacity < size) return Status::kCapacityExceeded;
  if (!finite(h.bounds_min_m.x) || !finite(h.bounds_min_m.y) || !finite(h.bounds_max_m.x) || !finite(h.bounds_max_m.y)) {
    return Status::kNonFiniteInput;
  }
  std::memset(out, 0, size);
  std::memcpy(out, "IFSI", 4);
  put_u16(out + 4, kSiteImageVersion);
  put_u16(out + 6, static_cast<std::uint16_t>(h.beacons));
  out[8] = h.has_bounds ? 1 : 0;
  out[9] = static_cast<std::uint8_t>(h.mode);
  put_u32(out + 12, h.particles);
  put_u32(out + 16, static_cast<std::uint32_t>(h.seed));
  put_u32(out + 20, static_cast<std::uint32_t>(h.seed >> 32));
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
  put_u32(out + size - 4, crc32(out, size - 4));
  *written = size;
  return Status::kOk;
}

Status decode_site_image(const std::uint8_t* data, std::size_t size, SiteImageHeader* h, SiteImageBeacon* beacons,
                         std::size_t capacity) {
  if (!data || !h || size < site_image_size(0) || std::memcmp(data, "IFSI", 4) != 0) return Status::kInvalidArgument;
  if (get_u16(data + 4) != kSiteImageVersion) return Status::kInvalidArgument;
  const std::size_t n = get_u16(data + 6);
  if (size != site_image_size(n)) return Status::kInvalidArgument;
  if (crc32(data, size - 4) != get_u32(data + size - 4)) return Status::kInvalidArgument;
  if (n > capacity || (n > 0 && !beacons)) return Status::kCapacityExceeded;
  SiteImageHeader out;
  out.beacons = n;
  out.has_bounds = (data[8] & 1) != 0;
  if (data[9] > static_cast<std::uint8_t>(Mode::kBest)) return Status::kInvalidConfig;
  out.mode = static_cast<Mode>(data[9]);
  out.particles = get_u32(data + 12);
  out.seed = static_cast<std::uint64_t>(get_u32(data + 16)) | (static_cast<std::uint64_t>(get_u32(data + 20)) << 32);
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
    if (b.info.model.validate() != Status::kOk) return Status::kInvalidConfig;
    beacons[i] = b;
  }
  *h = out;
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
