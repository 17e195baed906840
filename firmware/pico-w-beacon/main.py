# indoorfuse beacon for the Raspberry Pi Pico W under MicroPython (seed report Algorithm 1):
# advertise a device name and a 128-bit service UUID every 100 ms, blink the LED every second.
# Copy payload.py and this file to the board (e.g. `mpremote cp payload.py main.py :`).
import bluetooth
import machine
import time

from payload import advertising_payload

DEVICE_NAME = "ifuse-b1"  # at most 8 bytes beside a 128-bit UUID (31-byte payload)
SERVICE_UUID = "6e400001-b5a3-f393-e0a9-e50e24dcca9e"  # one UUID per beacon
INTERVAL_US = 100_000


def main():
    ble = bluetooth.BLE()
    ble.active(True)
    ble.gap_advertise(INTERVAL_US, adv_data=advertising_payload(DEVICE_NAME, SERVICE_UUID))
    led = machine.Pin("LED", machine.Pin.OUT)
    while True:
        led.toggle()
        time.sleep_ms(1000)


main()
