/* Arm MPS2 AN386 / AN500 as QEMU maps them: ZBT SSRAM1 (code) at 0, ZBT SSRAM2&3 (data) at
   0x20000000, 4 MiB each. The firmware's own budgets (flash <= 128 KiB, RAM <= 64 KiB, stack
   <= 32 KiB) are checked on the image, not imposed by these lengths. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
