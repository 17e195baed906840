"""Host CPython tests of the Pico W beacon's advertising payload."""
import os
import sys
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


if __name__ == "__main__":
    unittest.main()
