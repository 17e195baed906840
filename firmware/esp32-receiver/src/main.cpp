// Arduino-ESP32 glue for the indoorfuse receiver (ESP32-S3 + BNO085): a few lines per hardware
// call around ReceiverApp. Not built in CI (no ESP32 toolchain there); see ../README.md.
#include <Adafruit_BNO08x.h>
#include <Arduino.h>
#include <NimBLEDevice.h>
#include <SD.h>

#include "indoorfuse/fusion/site_image.hpp"
#include "receiver_app.hpp"

namespace {

using namespace indoorfuse;

constexpr std::size_t kParticles = 5000;
constexpr std::size_t kMaxSiteBeacons = 256;  // site.bin capacity: 64 bytes of RAM each
// site.bin's radio map capacity (fields x rows x cols values, 4 bytes each, held twice: in the
// file's bytes and decoded): 4 beacons over a 20 x 12 m floor at 0.5 m.
constexpr std::size_t kMaxMapValues = 4096;
// site.bin's walls: 256 segments (16 bytes each), an index of up to 2,048 cells of 2 m (a
// building of some 90 x 90 m) and 4,096 entries, and a 16 KB clearance grid (32 x 32 m at
// 0.25 m; a larger site runs without it, exactly and a little slower): 28 KB of RAM.
using SiteWalls = fusion::WallStorage<256, 2048, 4096, 16384>;
SiteWalls g_site_walls;
const char* const kBeaconUuids[] = {"6e400001-b5a3-f393-e0a9-e50e24dcca9e",
                                    "6e400002-b5a3-f393-e0a9-e50e24dcca9e",
                                    "6e400003-b5a3-f393-e0a9-e50e24dcca9e"};

class MillisClock : public firmware::Clock {
 public:
  Timestamp now() override { return Timestamp::from_us(static_cast<std::int64_t>(esp_timer_get_time())); }
};

class FreeRtosLock : public firmware::Lock {
 public:
  FreeRtosLock() : m_(xSemaphoreCreateMutex()) {}
  void lock() override { xSemaphoreTake(m_, portMAX_DELAY); }
  void unlock() override { xSemaphoreGive(m_); }

 private:
  SemaphoreHandle_t m_;
};

class NimBleScanner : public firmware::BleScanner {
 public:
  NimBleScanner() {
    NimBLEDevice::init("");
    scan_ = NimBLEDevice::getScan();
    scan_->setActiveScan(false);
    scan_->setInterval(64);  // 40 ms in 0.625 ms units (seed: 40 ms interval)
    scan_->setWindow(32);    // 20 ms (seed: 20 ms window)
  }
  std::size_t scan_window(firmware::ScanResult* out, std::size_t capacity) override {
    NimBLEScanResults results = scan_->start(1, false);  // seed: 1 s windows
    std::size_t n = 0;
    for (int i = 0; i < results.getCount() && n < capacity; ++i) {
      NimBLEAdvertisedDevice d = results.getDevice(i);
      if (!d.haveServiceUUID()) continue;
      std::strncpy(out[n].id, d.getServiceUUID().toString().c_str(), sizeof out[n].id - 1);
      out[n].rssi_dbm = static_cast<float>(d.getRSSI());
      ++n;
    }
    scan_->clearResults();
    return n;
  }

 private:
  NimBLEScan* scan_;
};

class Bno085 : public firmware::Imu {
 public:
  bool begin() {
    if (!bno_.begin_I2C()) return false;
    bno_.enableReport(SH2_GAME_ROTATION_VECTOR, 10000);  // 100 Hz
    bno_.enableReport(SH2_ACCELEROMETER, 8000);          // 125 Hz
    return true;
  }
  bool read(firmware::ImuReading* r) override {
    sh2_SensorValue_t v;
    if (!bno_.getSensorEvent(&v)) return false;
    if (v.sensorId == SH2_GAME_ROTATION_VECTOR) {
      r->kind = firmware::ImuReading::Kind::kQuaternion;
      r->q = {v.un.gameRotationVector.real, v.un.gameRotationVector.i, v.un.gameRotationVector.j,
              v.un.gameRotationVector.k};
    } else {
      r->kind = firmware::ImuReading::Kind::kAccel;
      r->vector = {v.un.accelerometer.x, v.un.accelerometer.y, v.un.accelerometer.z};
    }
    return true;
  }

 private:
  Adafruit_BNO08x bno_;
};

class SdStorage : public firmware::Storage {
 public:
  bool begin() {
    if (!SD.begin()) return false;
    // Append: a reboot or brown-out must not erase the walk recorded so far (the app writes
    // "# boot" before the new run; the host's reader joins the two).
    file_ = SD.open("/indoorfuse.log", FILE_APPEND);
    return static_cast<bool>(file_);
  }
  bool write(const char* data, std::size_t size) override { return file_.write(reinterpret_cast<const uint8_t*>(data), size) == size; }
  bool flush() override {
    file_.flush();
    return true;
  }
  bool empty() override { return file_.size() == 0; }

 private:
  File file_;
};

MillisClock g_clock;
FreeRtosLock* g_lock;
NimBleScanner* g_scanner;
Bno085 g_imu;
SdStorage g_sd;
fusion::LocalizerWithStorage<kParticles>* g_engine;
firmware::ReceiverApp* g_app;

void ble_task(void*) {
  for (;;) g_app->ble_task_iteration(*g_scanner);
}

void imu_task(void*) {
  for (;;) {
    if (g_app->imu_task_iteration(g_imu) == 0) vTaskDelay(1);
  }
}

/// The site and engine settings from /site.bin on the card (`indoorfuse site --compile`), else
/// the compiled-in placeholder; either way a status line on the serial port.
struct BootSite {
  fusion::SiteInfo site;
  fusion::LocalizerConfig config = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  const char* const* ids = nullptr;
  std::size_t count = 0;
};

BootSite load_site() {
  static fusion::SiteImageBeacon image_beacons[kMaxSiteBeacons];
  static fusion::BeaconInfo infos[kMaxSiteBeacons];
  static const char* ids[kMaxSiteBeacons];
  static std::uint8_t bytes[fusion::site_image_size(kMaxSiteBeacons, 256, 256, true, true, kMaxMapValues)];
  static Real map_values[kMaxMapValues];
  static fusion::RadioMap map;
  BootSite out;
  File f = SD.open("/site.bin", FILE_READ);
  if (f) {
    const std::size_t n = f.read(bytes, sizeof bytes);
    f.close();
    fusion::SiteImageHeader h;
    const Status st =
        fusion::decode_site_image(bytes, n, &h, image_beacons, kMaxSiteBeacons, g_site_walls.walls, 256, &map,
                                  map_values, kMaxMapValues);
    const bool fits = st == Status::kOk && h.config.validate(kParticles) == Status::kOk;
    if (fits) {
      for (std::size_t i = 0; i < h.beacons; ++i) {
        infos[i] = image_beacons[i].info;
        ids[i] = image_beacons[i].id;
        // A multi-floor site: the floors its beacons are on (each particle then keeps a floor).
        const std::int32_t f = infos[i].floor;
        out.site.min_floor = i == 0 ? f : (f < out.site.min_floor ? f : out.site.min_floor);
        out.site.max_floor = i == 0 ? f : (f > out.site.max_floor ? f : out.site.max_floor);
      }
      out.site.has_floors = out.site.max_floor > out.site.min_floor;
      out.site.beacons = Span<const fusion::BeaconInfo>(infos, h.beacons);
      out.site.has_bounds = h.has_bounds;
      out.site.bounds_min_m = h.bounds_min_m;
      out.site.bounds_max_m = h.bounds_max_m;
      out.config = h.config;
      out.ids = ids;
      out.count = h.beacons;
      const Status walls = g_site_walls.build(h.walls);
      if (walls == Status::kOk && h.walls > 0) {
        out.site.walls = &g_site_walls.map;
        Serial.printf("indoorfuse: site.bin: %u walls%s\n", static_cast<unsigned>(h.walls),
                      g_site_walls.has_clearance ? "" : " (no clearance grid: the site is larger than it)");
      } else if (walls != Status::kOk) {
        Serial.printf("indoorfuse: site.bin's %u walls do not fit this build's index (%s); running without them\n",
                      static_cast<unsigned>(h.walls), to_string(walls));
      }
      if (h.has_radio_map) {
        // The fingerprint likelihood for the mapped beacons (decision 0020; BeaconInfo::map_field).
        out.site.radio_map = &map;
        Serial.printf("indoorfuse: site.bin: a radio map of %u beacons, %u x %u nodes\n",
                      static_cast<unsigned>(map.fields), static_cast<unsigned>(map.cols), static_cast<unsigned>(map.rows));
      }
      Serial.printf("indoorfuse: site.bin: %u beacons, mode %s, %u particles, %u unknown settings\n",
                    static_cast<unsigned>(h.beacons), fusion::to_string(h.config.mode),
                    static_cast<unsigned>(out.config.pf.filter.particles), static_cast<unsigned>(h.unknown_entries));
      return out;
    }
    Serial.printf("indoorfuse: site.bin refused (%s); using the compiled-in site\n",
                  st != Status::kOk ? to_string(st) : "its engine config does not fit this build");
  } else {
    Serial.println("indoorfuse: no site.bin on the card; using the compiled-in site");
  }
  // The placeholder: three beacons of the seed's room, from `indoorfuse calibrate pathloss`.
  static const fusion::BeaconInfo kSiteBeacons[3] = {{{0.0f, 0.0f}, {-59.0f, 1.6f, 4.0f}},
                                                     {{3.5f, 0.0f}, {-61.0f, 1.6f, 4.0f}},
                                                     {{1.75f, 4.6f}, {-58.0f, 1.6f, 4.0f}}};
  out.site.beacons = kSiteBeacons;
  out.ids = kBeaconUuids;
  out.count = 3;
  return out;
}

}  // namespace

void setup() {
  Serial.begin(115200);
  const bool sd = g_sd.begin();
  static const BootSite boot = load_site();
  static fusion::LocalizerWithStorage<kParticles> engine(boot.config, boot.site);
  g_engine = &engine;
  static FreeRtosLock lock;
  g_lock = &lock;
  static NimBleScanner scanner;
  g_scanner = &scanner;
  g_imu.begin();
  firmware::ReceiverConfig rc;
  rc.beacon_ids = boot.ids;
  rc.beacon_count = boot.count;
  static firmware::ReceiverApp app(rc, engine.engine(), lock, g_clock, sd ? &g_sd : nullptr);
  g_app = &app;
  xTaskCreatePinnedToCore(ble_task, "ble", 8192, nullptr, 1, nullptr, 0);
  xTaskCreatePinnedToCore(imu_task, "imu", 8192, nullptr, 2, nullptr, 1);
}

void loop() {
  // Every 250 ms: the log buffer to the card (under the tasks' lock, inside flush_log); once a
  // second: the estimate to the serial port.
  static std::uint32_t ticks = 0;
  if (g_app) g_app->flush_log();
  fusion::Estimate e;
  char line[96];
  if (g_app && ++ticks % 4 == 0 && g_app->latest(&e)) {
    Serial.write(line, static_cast<std::size_t>(firmware::ReceiverApp::format_estimate(e, line, sizeof line)));
  }
  delay(250);
}
