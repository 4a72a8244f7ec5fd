#!/usr/bin/env python3
"""Sum the sizes of the .text sections in an rlib (an ar archive of ELF objects).

Usage: text-size.py target/thumbv7em-none-eabihf/release/libfcs_core.rlib
Prints the total .text bytes of the crate's own code (the monomorphised controller step is in
it through `vehicle::step_seed_f32`); libm and core functions it calls are linked from their
own libraries and are not counted.
"""
import struct
import sys


def elf_text_bytes(data: bytes) -> int:
    if data[:4] != b"\x7fELF" or data[4] != 1:  # 32-bit ELF only (Cortex-M)
        return 0
    end = "<" if data[5] == 1 else ">"
    shoff, = struct.unpack_from(end + "I", data, 0x20)
    shentsize, shnum, shstrndx = struct.unpack_from(end + "HHH", data, 0x2E)
    headers = [struct.unpack_from(end + "IIIIIIIIII", data, shoff + i * shentsize) for i in range(shnum)]
    strtab = headers[shstrndx]
    names = data[strtab[4]:strtab[4] + strtab[5]]
    total = 0
    for h in headers:
        name = names[h[0]:names.index(b"\0", h[0])].decode()
        if name == ".text" or name.startswith(".text."):
            total += h[5]
    return total


def members(archive: bytes):
    assert archive[:8] == b"!<arch>\n", "not an ar archive"
    pos = 8
    while pos + 60 <= len(archive):
        header = archive[pos:pos + 60]
        size = int(header[48:58].decode().strip())
        yield header[:16].decode().strip(), archive[pos + 60:pos + 60 + size]
        pos += 60 + size + (size & 1)


def main() -> None:
    data = open(sys.argv[1], "rb").read()
    total = sum(elf_text_bytes(body) for _name, body in members(data))
    print(f"{sys.argv[1]}: .text {total} bytes ({total / 1024:.1f} KiB)")


if __name__ == "__main__":
    main()
