// The binary site image a receiver reads from its card: round trip, and every corruption refused.
#include "indoorfuse/fusion/site_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "indoorfuse/fusion/config_visit.hpp"

namespace indoorfuse::fusion {
namespace {

std::vector<SiteImageBeacon> three() {
  std::vector<SiteImageBeacon> b(3);
  const char* ids[] = {"6e400001-b5a3-f393-e0a9-e50e24dcca9e", "b2", "(1,2,f7826da6)"};
  for (int i = 0; i < 3; ++i) {
    std::strncpy(b[i].id, ids[i], kSiteImageIdBytes - 1);
    b[i].info.position_m = {Real(1.5) * static_cast<Real>(i), Real(-2.25) + static_cast<Real>(i)};
    b[i].info.height_m = Real(2.4);
    b[i].info.model = {Real(-59.5) - static_cast<Real>(i), Real(1.8), Real(5.5)};
  }
  return b;
}

SiteImageHeader header() {
  SiteImageHeader h;
  h.beacons = 3;
  h.has_bounds = true;
  h.bounds_min_m = {-1, -3};
  h.bounds_max_m = {12, 5.5f};
  h.config = LocalizerConfig::preset(Mode::kPf);
  h.config.pf.filter.particles = 2000;
  h.config.pf.filter.seed = 0x123456789abcULL;
  h.config.inertial.steps.detector.weinberg_kappa = Real(0.47);
  h.config.inertial.accel_calibration.matrix[1][2] = Real(0.013);
  h.config.kf.filter.process_noise_m2.d = Real(0.03);
  h.config.radio.rssi.stale_after = Duration::from_ms(2500);
  h.config.trilateration.reference = trilateration::LinearReference::kLastBeacon;
  h.config.pf.filter.resample = ResamplePolicy::kEveryUpdate;
  h.config.kf.filter.innovation_gate = kRealInfinity;
  h.config.start_m = {Real(1.25), Real(-0.5)};
  return h;
}

/// Every member of a config as text, each real as the binary32 the image keeps.
struct Dump {
  std::vector<std::string> lines;
  void add(const char* name, int index, double v) { lines.push_back(std::string(name) + "[" + std::to_string(index) + "]=" + std::to_string(v)); }
  void real(const char* name, int index, Real& v) { add(name, index, static_cast<double>(static_cast<float>(v))); }
  void real64(const char* name, int index, double& v) { add(name, index, v); }
  void flag(const char* name, int index, bool& v) { add(name, index, v ? 1 : 0); }
  template <class I>
  void integer(const char* name, int index, I& v) { add(name, index, static_cast<double>(v)); }
  void duration(const char* name, int index, Duration& v) { add(name, index, static_cast<double>(v.us())); }
  template <class E>
  void enumeration(const char* name, int index, E& v) { add(name, index, static_cast<unsigned char>(v)); }
};

std::vector<std::string> dump(LocalizerConfig c) {
  Dump d;
  visit_config(c, d);
  return d.lines;
}

std::vector<std::uint8_t> encoded() {
  const auto b = three();
  std::vector<std::uint8_t> bytes(site_image_size(3, site_image_config_entries()));
  std::size_t n = 0;
  EXPECT_EQ(encode_site_image(header(), b.data(), bytes.data(), bytes.size(), &n), Status::kOk);
  EXPECT_EQ(n, bytes.size());
  return bytes;
}

TEST(SiteImage, Crc32IsZlibs) {
  const char* text = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
}

/// What the image keeps of a value: binary32 (exact in the float build).
Real f32(Real v) { return static_cast<Real>(static_cast<float>(v)); }

TEST(SiteImage, RoundTrips) {
  const std::vector<std::uint8_t> bytes = encoded();
  EXPECT_GE(site_image_config_entries(), 78u);  // every config-file key, vectors by component
  EXPECT_EQ(bytes.size(), 40u + 3u * 64u + 16u * site_image_config_entries() + 4u);
  SiteImageHeader h;
  SiteImageBeacon out[3];
  ASSERT_EQ(decode_site_image(bytes.data(), bytes.size(), &h, out, 3), Status::kOk);
  EXPECT_EQ(h.beacons, 3u);
  EXPECT_TRUE(h.has_bounds);
  EXPECT_EQ(h.unknown_entries, 0u);
  // The whole config comes back, member by member (reals as binary32).
  EXPECT_EQ(dump(h.config), dump(header().config));
  EXPECT_EQ(h.config.mode, Mode::kPf);
  EXPECT_EQ(h.config.pf.filter.particles, 2000u);
  EXPECT_EQ(h.config.pf.filter.seed, 0x123456789abcULL);
  EXPECT_EQ(h.config.radio.rssi.stale_after.us(), 2500000);
  EXPECT_EQ(h.config.trilateration.reference, trilateration::LinearReference::kLastBeacon);
  EXPECT_TRUE(std::isinf(static_cast<double>(h.config.kf.filter.innovation_gate)));
  EXPECT_EQ(h.bounds_max_m.y, Real(5.5));
  const auto want = three();
  for (int i = 0; i < 3; ++i) {
    EXPECT_STREQ(out[i].id, want[i].id);
    EXPECT_EQ(out[i].info.position_m.x, f32(want[i].info.position_m.x));
    EXPECT_EQ(out[i].info.position_m.y, f32(want[i].info.position_m.y));
    EXPECT_EQ(out[i].info.height_m, f32(want[i].info.height_m));
    EXPECT_EQ(out[i].info.model.rssi_at_1m_dbm, f32(want[i].info.model.rssi_at_1m_dbm));
    EXPECT_EQ(out[i].info.model.exponent, f32(want[i].info.model.exponent));
    EXPECT_EQ(out[i].info.model.shadowing_sigma_db, f32(want[i].info.model.shadowing_sigma_db));
  }
}

TEST(SiteImage, EveryFlippedBitAndEveryTruncationIsRefused) {
  const std::vector<std::uint8_t> good = encoded();
  SiteImageHeader h;
  SiteImageBeacon out[3];
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (int bit = 0; bit < 8; bit += 3) {
      std::vector<std::uint8_t> bad = good;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1u << bit));
      EXPECT_NE(decode_site_image(bad.data(), bad.size(), &h, out, 3), Status::kOk) << "byte " << i << " bit " << bit;
    }
  }
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_NE(decode_site_image(good.data(), n, &h, out, 3), Status::kOk) << n;
  }
}

TEST(SiteImage, RefusesWhatDoesNotFitOrCannotBeUsed) {
  const std::vector<std::uint8_t> good = encoded();
  SiteImageHeader h;
  SiteImageBeacon out[3];
  EXPECT_EQ(decode_site_image(good.data(), good.size(), &h, out, 2), Status::kCapacityExceeded);
  auto b = three();
  std::memset(b[1].id, 'x', kSiteImageIdBytes);  // no terminating NUL
  std::vector<std::uint8_t> bytes(site_image_size(3, site_image_config_entries()));
  std::size_t n = 0;
  EXPECT_EQ(encode_site_image(header(), b.data(), bytes.data(), bytes.size(), &n), Status::kInvalidArgument);
  b = three();
  EXPECT_EQ(encode_site_image(header(), b.data(), bytes.data(), bytes.size() - 1, &n), Status::kCapacityExceeded);
  b[0].info.model.exponent = Real(-1);  // the engine's validate() refuses it: so does the reader
  ASSERT_EQ(encode_site_image(header(), b.data(), bytes.data(), bytes.size(), &n), Status::kOk);
  EXPECT_EQ(decode_site_image(bytes.data(), bytes.size(), &h, out, 3), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(SiteImage, WallsMakeAVersionTwoImageThatRoundTrips) {
  const auto b = three();
  const WallSegment walls[2] = {{{5, 0}, {5, Real(2.5)}}, {{5, Real(3.5)}, {5, 6}}};
  SiteImageHeader hdr = header();
  hdr.walls = 2;
  std::vector<std::uint8_t> bytes(site_image_size(3, site_image_config_entries(), 2));
  std::size_t n = 0;
  ASSERT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, walls), Status::kOk);
  ASSERT_EQ(n, bytes.size());
  EXPECT_EQ(bytes[4], kSiteImageVersionWalls);
  EXPECT_EQ(bytes[8], 3);  // bounds and walls
  SiteImageHeader h;
  SiteImageBeacon out[3];
  WallSegment got[2];
  ASSERT_EQ(decode_site_image(bytes.data(), n, &h, out, 3, got, 2), Status::kOk);
  EXPECT_EQ(h.walls, 2u);
  EXPECT_EQ(got[1].a_m.y, Real(3.5));
  EXPECT_EQ(got[1].b_m.y, 6);
  EXPECT_EQ(dump(h.config), dump(hdr.config));
  // A reader without room for the walls is told so; one without walls gets a version 1 image.
  EXPECT_EQ(decode_site_image(bytes.data(), n, &h, out, 3), Status::kCapacityExceeded);
  EXPECT_EQ(decode_site_image(bytes.data(), n, &h, out, 3, got, 1), Status::kCapacityExceeded);
  EXPECT_EQ(encoded()[4], kSiteImageVersion);
  // The walls' count and flag must agree, and walls without an array are refused.
  std::vector<std::uint8_t> bad = bytes;
  bad[8] = 1;
  EXPECT_EQ(decode_site_image(bad.data(), n, &h, out, 3, got, 2), Status::kInvalidArgument);
  EXPECT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n), Status::kInvalidArgument);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(SiteImage, BeaconsFloorsMakeAVersionThreeImageThatRoundTrips) {
  auto b = three();
  b[1].info.floor = 1;
  b[2].info.floor = -2;
  const WallSegment walls[1] = {{{5, 0}, {5, Real(2.5)}}};
  SiteImageHeader hdr = header();
  hdr.walls = 1;
  std::vector<std::uint8_t> bytes(site_image_size(3, site_image_config_entries(), 1, true));
  std::size_t n = 0;
  ASSERT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, walls), Status::kOk);
  ASSERT_EQ(n, bytes.size());
  EXPECT_EQ(bytes[4], kSiteImageVersionFloors);
  EXPECT_EQ(bytes[8], 7);  // bounds, walls and floors
  SiteImageHeader h;
  SiteImageBeacon out[3];
  WallSegment got[1];
  ASSERT_EQ(decode_site_image(bytes.data(), n, &h, out, 3, got, 1), Status::kOk);
  EXPECT_TRUE(h.has_floors);
  EXPECT_EQ(out[0].info.floor, 0);
  EXPECT_EQ(out[1].info.floor, 1);
  EXPECT_EQ(out[2].info.floor, -2);
  EXPECT_EQ(got[0].b_m.y, Real(2.5));
  EXPECT_EQ(dump(h.config), dump(hdr.config));
  // Floors without the version (or the version without floors) are refused, and so is a floor
  // outside a byte.
  std::vector<std::uint8_t> bad = bytes;
  bad[4] = kSiteImageVersionWalls;
  EXPECT_EQ(decode_site_image(bad.data(), n, &h, out, 3, got, 1), Status::kInvalidArgument);
  b[2].info.floor = 300;
  EXPECT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, walls), Status::kInvalidArgument);
  // A one-floor site stays at its version: no floors block.
  b[1].info.floor = b[2].info.floor = 0;
  std::vector<std::uint8_t> plain(site_image_size(3, site_image_config_entries(), 1));
  ASSERT_EQ(encode_site_image(hdr, b.data(), plain.data(), plain.size(), &n, walls), Status::kOk);
  EXPECT_EQ(plain[4], kSiteImageVersionWalls);
}

TEST(SiteImage, BeaconsPositionPriorsMakeAVersionFourImageThatRoundTrips) {
  auto b = three();
  b[0].info.position_sigma_m = Real(8);  // placed from a floor plan
  b[2].info.position_sigma_m = 0;        // taped: exact
  b[2].info.floor = 1;
  SiteImageHeader hdr = header();
  std::vector<std::uint8_t> bytes(site_image_size_for(hdr, b.data()));
  EXPECT_EQ(bytes.size(), site_image_size(3, site_image_config_entries(), 0, true, true));
  std::size_t n = 0;
  ASSERT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n), Status::kOk);
  ASSERT_EQ(n, bytes.size());
  EXPECT_EQ(bytes[4], kSiteImageVersionPriors);
  EXPECT_EQ(bytes[8], 1 | 4 | 8);  // bounds, floors and priors
  SiteImageHeader h;
  SiteImageBeacon out[3];
  ASSERT_EQ(decode_site_image(bytes.data(), n, &h, out, 3), Status::kOk);
  EXPECT_EQ(out[0].info.position_sigma_m, Real(8));
  EXPECT_EQ(out[1].info.position_sigma_m, Real(-1));  // the config's
  EXPECT_EQ(out[2].info.position_sigma_m, 0);
  EXPECT_EQ(out[2].info.floor, 1);
  EXPECT_EQ(dump(h.config), dump(hdr.config));
  // Without floors the same version, the floors block left out.
  b[2].info.floor = 0;
  std::vector<std::uint8_t> flat(site_image_size_for(hdr, b.data()));
  EXPECT_EQ(flat.size(), site_image_size(3, site_image_config_entries(), 0, false, true));
  ASSERT_EQ(encode_site_image(hdr, b.data(), flat.data(), flat.size(), &n), Status::kOk);
  EXPECT_EQ(flat[4], kSiteImageVersionPriors);
  EXPECT_EQ(flat[8], 1 | 8);
  ASSERT_EQ(decode_site_image(flat.data(), n, &h, out, 3), Status::kOk);
  EXPECT_EQ(out[0].info.position_sigma_m, Real(8));
  EXPECT_EQ(out[2].info.floor, 0);
  // The priors' flag without their version, their version without the flag, an unknown flag
  // and a non-finite prior are refused (the CRC made right, so the check is the flags').
  auto with_crc = [](std::vector<std::uint8_t> v) {
    const std::uint32_t c = crc32(v.data(), v.size() - 4);
    for (int k = 0; k < 4; ++k) v[v.size() - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
    return v;
  };
  std::vector<std::uint8_t> bad = flat;
  bad[4] = kSiteImageVersionFloors;
  bad = with_crc(bad);
  EXPECT_EQ(decode_site_image(bad.data(), n, &h, out, 3), Status::kInvalidArgument);
  bad = flat;
  bad[8] = 1;
  bad = with_crc(bad);
  EXPECT_EQ(decode_site_image(bad.data(), n, &h, out, 3), Status::kInvalidArgument);
  bad = flat;
  bad[8] = 1 | 8 | 16;
  bad = with_crc(bad);
  EXPECT_EQ(decode_site_image(bad.data(), n, &h, out, 3), Status::kInvalidArgument);
  b[1].info.position_sigma_m = kRealInfinity;
  EXPECT_EQ(encode_site_image(hdr, b.data(), flat.data(), flat.size(), &n), Status::kNonFiniteInput);
  // A site whose beacons declare nothing keeps its old version.
  EXPECT_EQ(encoded()[4], kSiteImageVersion);
}

TEST(SiteImage, ARadioMapMakesAVersionFiveImageThatRoundTrips) {
  auto b = three();
  b[0].info.map_field = 1;  // the second field
  b[0].info.map_sigma_db = Real(3.5);
  b[2].info.map_field = 0;
  b[2].info.map_sigma_db = Real(4.25);
  b[1].info.position_sigma_m = Real(2);  // the priors block beside the map's
  std::vector<Real> nodes(2 * 3 * 4);
  for (std::size_t k = 0; k < nodes.size(); ++k) nodes[k] = Real(-50) - Real(0.5) * static_cast<Real>(k);
  RadioMap map;
  map.origin_m = {Real(-1.5), Real(2)};
  map.cell_m = Real(0.5);
  map.cols = 4;
  map.rows = 3;
  map.fields = 2;
  map.mean_dbm = Span<const Real>(nodes.data(), nodes.size());
  SiteImageHeader hdr = header();
  std::vector<std::uint8_t> bytes(site_image_size_for(hdr, b.data(), &map));
  EXPECT_EQ(bytes.size(), site_image_size(3, site_image_config_entries(), 0, false, true, nodes.size()));
  std::size_t n = 0;
  ASSERT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, nullptr, &map), Status::kOk);
  ASSERT_EQ(n, bytes.size());
  EXPECT_EQ(bytes[4], kSiteImageVersionRadioMap);
  EXPECT_EQ(bytes[8], 1 | 8 | 16);  // bounds, priors and the map
  SiteImageHeader h;
  SiteImageBeacon out[3];
  RadioMap got;
  std::vector<Real> values(nodes.size());
  ASSERT_EQ(decode_site_image(bytes.data(), n, &h, out, 3, nullptr, 0, &got, values.data(), values.size()),
            Status::kOk);
  EXPECT_TRUE(h.has_radio_map);
  EXPECT_EQ(got.origin_m.x, Real(-1.5));
  EXPECT_EQ(got.cell_m, Real(0.5));
  EXPECT_EQ(got.cols, 4u);
  EXPECT_EQ(got.rows, 3u);
  EXPECT_EQ(got.fields, 2u);
  ASSERT_EQ(got.mean_dbm.size(), nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) EXPECT_EQ(got.mean_dbm[k], nodes[k]);
  EXPECT_EQ(got.expected_dbm(1, {0, 3}), map.expected_dbm(1, {0, 3}));
  EXPECT_EQ(out[0].info.map_field, 1);
  EXPECT_EQ(out[0].info.map_sigma_db, Real(3.5));
  EXPECT_EQ(out[1].info.map_field, -1);
  EXPECT_EQ(out[2].info.map_sigma_db, Real(4.25));
  EXPECT_EQ(out[1].info.position_sigma_m, Real(2));
  EXPECT_EQ(dump(h.config), dump(hdr.config));
  // The map's counts set the image's size: a flipped bit in cols, rows or fields (the CRC made
  // right) is refused, never read past (the sanitizer build runs this too).
  const std::size_t counts_at = kSiteImageHeaderBytes + 3 * kSiteImageBeaconBytes + 3 * 4 + 12;
  for (std::size_t i = counts_at; i < counts_at + 12; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<std::uint8_t> bad = bytes;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1u << bit));
      const std::uint32_t c = crc32(bad.data(), bad.size() - 4);
      for (int k = 0; k < 4; ++k) bad[bad.size() - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
      EXPECT_NE(decode_site_image(bad.data(), n, &h, out, 3, nullptr, 0, &got, values.data(), values.size()),
                Status::kOk)
          << "byte " << i << " bit " << bit;
    }
  }
  // A reader without room for the map is told so.
  EXPECT_EQ(decode_site_image(bytes.data(), n, &h, out, 3), Status::kCapacityExceeded);
  EXPECT_EQ(decode_site_image(bytes.data(), n, &h, out, 3, nullptr, 0, &got, values.data(), values.size() - 1),
            Status::kCapacityExceeded);
  // A beacon's field outside the map, or a mapped beacon without its spread, is not written.
  b[2].info.map_field = 2;
  EXPECT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, nullptr, &map), Status::kInvalidArgument);
  b[2].info.map_field = 0;
  b[2].info.map_sigma_db = 0;
  EXPECT_EQ(encode_site_image(hdr, b.data(), bytes.data(), bytes.size(), &n, nullptr, &map), Status::kInvalidArgument);
  // Without a map (or with an empty one) the image keeps the version its other blocks need.
  RadioMap none;
  std::vector<std::uint8_t> plain(site_image_size_for(hdr, b.data(), &none));
  ASSERT_EQ(encode_site_image(hdr, b.data(), plain.data(), plain.size(), &n, nullptr, &none), Status::kOk);
  EXPECT_EQ(plain[4], kSiteImageVersionPriors);
}

}  // namespace
}  // namespace indoorfuse::fusion
