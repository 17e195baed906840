# indoorfuse beacon for the Raspberry Pi Pico W under MicroPython (seed report Algorithm 1):
# advertise a device name and a 128-bit service UUID every 100 ms, blink the LED every second.
# Copy payload.py and this file to the board (e.g. `mpremote cp payload.py main.py :`).
#
# A beacon nobody watches must not stop advertising: if the radio fails to start or stops, it
# is restarted (radio off and on, advertising again) with a growing pause; after
# MAX_FAILURES failures in a row the board resets. Tested under CPython with fake bluetooth,
# machine and time modules (tests/firmware/test_pico_payload.py).
import bluetooth
import machine
import time

from payload import advertising_payload

DEVICE_NAME = "ifuse-b1"  # at most 8 bytes beside a 128-bit UUID (31-byte payload)
SERVICE_UUID = "6e400001-b5a3-f393-e0a9-e50e24dcca9e"  # one UUID per beacon
INTERVAL_US = 100_000
BLINK_MS = 1000
MAX_FAILURES = 5


def start_advertising(ble, adv_data):
    """Radio on and advertising; raises OSError when the radio refuses."""
    ble.active(True)
    ble.gap_advertise(INTERVAL_US, adv_data=adv_data)


def run(ble, led, adv_data):
    failures = 0
    while True:
        try:
            start_advertising(ble, adv_data)
            failures = 0
            while ble.active():
                led.toggle()
                time.sleep_ms(BLINK_MS)
            print("indoorfuse beacon: radio went off; restarting")
        except OSError as e:
            failures += 1
            print("indoorfuse beacon: advertising failed (%s), attempt %d of %d" % (e, failures, MAX_FAILURES))
            if failures >= MAX_FAILURES:
                machine.reset()
            try:
                ble.active(False)
            except OSError:
                pass
            time.sleep_ms(200 * failures)


def main():
    led = machine.Pin("LED", machine.Pin.OUT)
    run(bluetooth.BLE(), led, advertising_payload(DEVICE_NAME, SERVICE_UUID))


if __name__ == "__main__":
    main()
