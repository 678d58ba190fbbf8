/*
 * startup.c - the least a Cortex-M needs to run demos/board.c under QEMU's
 * MPS2 boards: a vector table (the initial stack pointer and the reset
 * handler), .bss cleared, the FPU enabled where there is one, and output
 * and exit through Arm semihosting (`bkpt 0xab`; QEMU's -semihosting),
 * which sends the PPM's bytes to the host's stdout. No C library stdio, no
 * heap: the board's only libc calls are memcpy and memset.
 */
#include <stddef.h>
#include <stdint.h>

int main(void);
void board_reset(void);
int board_write(int fd, const void *p, size_t n);

extern uint32_t __bss_start, __bss_end, __stack_top;

/* The initial stack pointer and the reset handler's address (its Thumb
 * bit set by the compiler). */
__attribute__((section(".vectors"), used)) static const uintptr_t vectors[2] = {
    (uintptr_t)&__stack_top, (uintptr_t)board_reset};

/* A semihosting call: operation op with the parameter block at arg. */
static uintptr_t semihost(uintptr_t op, const void *arg)
{
    register uintptr_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* The host's stdout (fd 1) or stderr (fd 2): SYS_OPEN of ":tt" with mode
 * "wb" (4) or "ab" (8), once. */
static intptr_t console(int fd)
{
    static intptr_t h[3] = {-1, -1, -1};
    if (h[fd] < 0) {
        uintptr_t block[3];
        block[0] = (uintptr_t)":tt";
        block[1] = (fd == 2) ? 9u : 5u; /* "ab" and "wb": binary, so no byte is translated */
        block[2] = 3;
        h[fd] = (intptr_t)semihost(0x01, block);
    }
    return h[fd];
}

/* SYS_WRITE of n bytes to the host's fd (1 stdout, 2 stderr); 1 if all
 * were written. */
int board_write(int fd, const void *p, size_t n)
{
    uintptr_t block[3];
    intptr_t h = console((fd == 2) ? 2 : 1);
    if (h < 0) {
        return 0;
    }
    block[0] = (uintptr_t)h;
    block[1] = (uintptr_t)p;
    block[2] = (uintptr_t)n;
    return semihost(0x05, block) == 0; /* the bytes not written: 0 */
}

/* SYS_EXIT_EXTENDED: ADP_Stopped_ApplicationExit with the exit code. */
static void board_exit(int code)
{
    uintptr_t block[2];
    block[0] = 0x20026;
    block[1] = (uintptr_t)code;
    for (;;) {
        semihost(0x20, block);
    }
}

void board_reset(void)
{
    uint32_t *p = &__bss_start;
#if defined(__ARM_FP)
    /* CP10 and CP11 full access: the FPU on (Cortex-M4F) */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    while (p < &__bss_end) {
        *p++ = 0;
    }
    board_exit(main());
}
