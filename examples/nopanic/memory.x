/* A generic Cortex-M part: 256 KiB flash, 64 KiB RAM. Only linked, never run. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM : ORIGIN = 0x20000000, LENGTH = 64K
}
