/* Nordic nRF51822 (Cortex-M0) of the BBC micro:bit, as qemu's microbit models it. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
