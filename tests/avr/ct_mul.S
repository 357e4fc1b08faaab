/*
 * Constant-time replacements for libgcc's __usmulhisi3 and __mulhisi3
 * (16 x 16 -> 32-bit multiplies with signed operands, in libgcc's calling
 * convention: operands in r26:r27 and r18:r19, the product in r22..r25,
 * only r0 and r1 clobbered, r1 zero on return). libgcc's versions finish
 * earlier when a signed operand is not negative; these apply the sign
 * corrections through masks instead. Linked only by
 * tests/tests/avr_engines.rs, to measure the generated code's own cycles
 * apart from libgcc's; the product is the same.
 */
    .text

/* r26:r27 signed times r18:r19 unsigned. */
    .global __usmulhisi3
__usmulhisi3:
    call __umulhisi3
    /* r0 = 0xFF when r27 is negative, else 0; subtract r18:r19 & r0 from the high word. */
    mov r0, r27
    lsl r0
    sbc r0, r0
    mov r1, r18
    and r1, r0
    sub r24, r1
    mov r1, r19
    and r1, r0
    sbc r25, r1
    clr r1
    ret

/* r26:r27 signed times r18:r19 signed. */
    .global __mulhisi3
__mulhisi3:
    call __umulhisi3
    /* r19 negative: subtract r26:r27 from the high word. */
    mov r0, r19
    lsl r0
    sbc r0, r0
    mov r1, r26
    and r1, r0
    sub r24, r1
    mov r1, r27
    and r1, r0
    sbc r25, r1
    /* r27 negative: subtract r18:r19 from the high word. */
    mov r0, r27
    lsl r0
    sbc r0, r0
    mov r1, r18
    and r1, r0
    sub r24, r1
    mov r1, r19
    and r1, r0
    sbc r25, r1
    clr r1
    ret
