"""BLE advertising payload for the indoorfuse beacon (seed report Algorithm 1).

Pure Python so that it is unit-tested under CPython on the host; main.py uses it on the
Pico W under MicroPython. The payload is a sequence of AD structures (Bluetooth Core Spec,
Vol 3, Part C, section 11): each is [length, AD type, data...], where length counts the type
byte and the data. At most 31 bytes in a legacy advertisement.
"""

AD_FLAGS = 0x01
AD_COMPLETE_128BIT_UUIDS = 0x07
AD_COMPLETE_LOCAL_NAME = 0x09
FLAGS_LE_GENERAL_DISCOVERABLE_BR_EDR_NOT_SUPPORTED = 0x06
MAX_LEGACY_PAYLOAD = 31


def uuid128_bytes(uuid):
    """The 16 bytes of a 128-bit UUID string in the order BLE sends them (little-endian:
    the reverse of the written form)."""
    digits = uuid.replace("-", "")
    if len(digits) != 32:
        raise ValueError("expected a 128-bit UUID, got %r" % uuid)
    return bytes(int(digits[i:i + 2], 16) for i in range(30, -2, -2))


def ad_structure(ad_type, data):
    if len(data) > 29:
        raise ValueError("AD data too long: %d bytes" % len(data))
    return bytes([len(data) + 1, ad_type]) + bytes(data)


def advertising_payload(name=None, service_uuid=None):
    """Flags, optional 128-bit service UUID, optional complete local name."""
    payload = ad_structure(AD_FLAGS, bytes([FLAGS_LE_GENERAL_DISCOVERABLE_BR_EDR_NOT_SUPPORTED]))
    if service_uuid:
        payload += ad_structure(AD_COMPLETE_128BIT_UUIDS, uuid128_bytes(service_uuid))
    if name:
        payload += ad_structure(AD_COMPLETE_LOCAL_NAME, name.encode())
    if len(payload) > MAX_LEGACY_PAYLOAD:
        raise ValueError("payload is %d bytes, more than %d: shorten the name" % (len(payload), MAX_LEGACY_PAYLOAD))
    return payload


def parse_payload(payload):
    """Splits a payload back into (type, data) records; raises ValueError if malformed."""
    records = []
    i = 0
    while i < len(payload):
        length = payload[i]
        if length == 0 or i + 1 + length > len(payload):
            raise ValueError("malformed AD structure at byte %d" % i)
        records.append((payload[i + 1], bytes(payload[i + 2:i + 1 + length])))
        i += 1 + length
    return records
