"""Host CPython tests of the Pico W beacon: its advertising payload, and main.py run against
fake bluetooth, machine and time modules (what MicroPython provides on the board)."""
import os
import runpy
import sys
import types
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "firmware", "pico-w-beacon"))

import payload  # noqa: E402


class PayloadTest(unittest.TestCase):
    def test_records_and_uuid_byte_order(self):
        p = payload.advertising_payload("b1", "6e400001-b5a3-f393-e0a9-e50e24dcca9e")
        records = payload.parse_payload(p)
        self.assertEqual(records[0], (0x01, bytes([0x06])))
        self.assertEqual(records[1][0], 0x07)
        # Little-endian on air: the written UUID's bytes reversed.
        self.assertEqual(records[1][1].hex(), "9ecadc240ee5a9e093f3a3b5010040" + "6e")
        self.assertEqual(records[2], (0x09, b"b1"))
        # Each length byte counts the type byte and the data.
        self.assertEqual(p[0], 2)
        self.assertEqual(p[3], 17)
        self.assertEqual(len(p), 3 + 18 + 4)

    def test_limits(self):
        with self.assertRaises(ValueError):
            payload.advertising_payload("a-name-far-too-long-for-31-bytes", "6e400001-b5a3-f393-e0a9-e50e24dcca9e")
        with self.assertRaises(ValueError):
            payload.uuid128_bytes("1234")
        with self.assertRaises(ValueError):
            payload.parse_payload(bytes([5, 0x09, 0x41]))
        # With a 128-bit UUID, 8 name bytes fill the 31-byte advertisement exactly.
        self.assertEqual(len(payload.advertising_payload("abcdefgh", "6e400001-b5a3-f393-e0a9-e50e24dcca9e")), 31)

    def test_flags_only(self):
        self.assertEqual(payload.advertising_payload(), bytes([2, 1, 6]))


class StopBeacon(Exception):
    """Raised by the fake clock to end the beacon's endless loop."""


class FakeBoard:
    """bluetooth, machine and time as MicroPython has them, recording what the beacon does."""

    def __init__(self, advertise_failures=0, radio_drops_after=None, sleeps=10):
        self.calls = []
        self.advertise_failures = advertise_failures
        self.radio_drops_after = radio_drops_after
        self.sleeps_left = sleeps
        self.toggles = 0
        self.resets = 0
        self.blinks = 0
        board = self

        class BLE:
            def __init__(self):
                self._active = False

            def active(self, value=None):
                if value is None:
                    if board.radio_drops_after is not None and board.blinks >= board.radio_drops_after:
                        board.radio_drops_after = None
                        self._active = False
                    return self._active
                board.calls.append(("active", value))
                self._active = value
                return value

            def gap_advertise(self, interval_us, adv_data=None):
                board.calls.append(("gap_advertise", interval_us, adv_data))
                if board.advertise_failures > 0:
                    board.advertise_failures -= 1
                    raise OSError(-1)

        class Pin:
            OUT = 1

            def __init__(self, name, mode):
                board.calls.append(("pin", name, mode))

            def toggle(self):
                board.toggles += 1

        def sleep_ms(ms):
            board.calls.append(("sleep_ms", ms))
            if ms == 1000:
                board.blinks += 1
            board.sleeps_left -= 1
            if board.sleeps_left <= 0:
                raise StopBeacon()

        def reset():
            board.resets += 1
            raise StopBeacon()

        self.modules = {
            "bluetooth": types.SimpleNamespace(BLE=BLE),
            "machine": types.SimpleNamespace(Pin=Pin, reset=reset),
            "time": types.SimpleNamespace(sleep_ms=sleep_ms),
        }

    def run_main(self):
        saved = {k: sys.modules.get(k) for k in self.modules}
        sys.modules.update(self.modules)
        try:
            with self.assertRaisesStop():
                runpy.run_path(MAIN, run_name="__main__")
        finally:
            for k, v in saved.items():
                if v is None:
                    sys.modules.pop(k, None)
                else:
                    sys.modules[k] = v

    class assertRaisesStop:
        def __enter__(self):
            return self

        def __exit__(self, kind, value, tb):
            return kind is StopBeacon

    def advertisements(self):
        return [c for c in self.calls if c[0] == "gap_advertise"]


MAIN = os.path.join(os.path.dirname(__file__), "..", "..", "firmware", "pico-w-beacon", "main.py")


class MainTest(unittest.TestCase):
    def test_advertises_every_100_ms_and_blinks_every_second(self):
        board = FakeBoard(sleeps=5)
        board.run_main()
        ads = board.advertisements()
        self.assertEqual(len(ads), 1)
        self.assertEqual(ads[0][1], 100_000)
        expected = payload.advertising_payload("ifuse-b1", "6e400001-b5a3-f393-e0a9-e50e24dcca9e")
        self.assertEqual(ads[0][2], expected)
        self.assertEqual(board.calls[0], ("pin", "LED", 1))
        self.assertIn(("active", True), board.calls)
        self.assertEqual(board.toggles, 5)
        self.assertEqual([c for c in board.calls if c[0] == "sleep_ms"], [("sleep_ms", 1000)] * 5)

    def test_restarts_after_a_failure(self):
        board = FakeBoard(advertise_failures=2, sleeps=6)
        board.run_main()
        ads = board.advertisements()
        self.assertEqual(len(ads), 3)  # two failures, then advertising
        self.assertEqual(board.resets, 0)
        self.assertGreaterEqual(board.calls.count(("active", False)), 2)  # radio cycled
        self.assertIn(("sleep_ms", 200), board.calls)
        self.assertIn(("sleep_ms", 400), board.calls)
        self.assertGreater(board.toggles, 0)

    def test_restarts_when_the_radio_goes_off(self):
        board = FakeBoard(radio_drops_after=2, sleeps=5)
        board.run_main()
        self.assertEqual(len(board.advertisements()), 2)

    def test_resets_the_board_after_repeated_failures(self):
        board = FakeBoard(advertise_failures=100, sleeps=100)
        board.run_main()
        self.assertEqual(board.resets, 1)
        self.assertEqual(len(board.advertisements()), 5)
        self.assertEqual(board.toggles, 0)


if __name__ == "__main__":
    unittest.main()
