// SPDX-License-Identifier: Apache-2.0
// OTG FS device-mode driver, written from RM0090 chapter 34 (register map
// 34.16, device programming model 34.17). One packet per endpoint in flight,
// as usb_dcd.h promises, so a TX FIFO only ever holds one packet.
#include "usb_otgfs_stm32.h"

#include "board_wake.h"
#include "clock.h"
#include "gpio.h"
#include "isr.h"
#include "stm32f405_regs.h"

#define OTG_BASE 0x50000000u
#define OTG_GOTGCTL REG32(OTG_BASE + 0x000u)
#define OTG_GAHBCFG REG32(OTG_BASE + 0x008u)
#define OTG_GUSBCFG REG32(OTG_BASE + 0x00Cu)
#define OTG_GRSTCTL REG32(OTG_BASE + 0x010u)
#define OTG_GINTSTS REG32(OTG_BASE + 0x014u)
#define OTG_GINTMSK REG32(OTG_BASE + 0x018u)
#define OTG_GRXSTSP REG32(OTG_BASE + 0x020u)
#define OTG_GRXFSIZ REG32(OTG_BASE + 0x024u)
#define OTG_DIEPTXF0 REG32(OTG_BASE + 0x028u)
#define OTG_GCCFG REG32(OTG_BASE + 0x038u)
#define OTG_DIEPTXF(n) REG32(OTG_BASE + 0x104u + 4u * ((n)-1u)) // n = 1..3
#define OTG_DCFG REG32(OTG_BASE + 0x800u)
#define OTG_DCTL REG32(OTG_BASE + 0x804u)
#define OTG_DIEPMSK REG32(OTG_BASE + 0x810u)
#define OTG_DOEPMSK REG32(OTG_BASE + 0x814u)
#define OTG_DAINT REG32(OTG_BASE + 0x818u)
#define OTG_DAINTMSK REG32(OTG_BASE + 0x81Cu)
#define OTG_DIEPCTL(n) REG32(OTG_BASE + 0x900u + 0x20u * (n))
#define OTG_DIEPINT(n) REG32(OTG_BASE + 0x908u + 0x20u * (n))
#define OTG_DIEPTSIZ(n) REG32(OTG_BASE + 0x910u + 0x20u * (n))
#define OTG_DOEPCTL(n) REG32(OTG_BASE + 0xB00u + 0x20u * (n))
#define OTG_DOEPINT(n) REG32(OTG_BASE + 0xB08u + 0x20u * (n))
#define OTG_DOEPTSIZ(n) REG32(OTG_BASE + 0xB10u + 0x20u * (n))
#define OTG_PCGCCTL REG32(OTG_BASE + 0xE00u)
#define OTG_FIFO(n) REG32(OTG_BASE + 0x1000u * ((n) + 1u))

#define GAHBCFG_GINTMSK (1u << 0)
#define GUSBCFG_TRDT_SHIFT 10u
#define GUSBCFG_TRDT_MASK (0xFu << 10)
#define GUSBCFG_FDMOD (1u << 30)
#define GRSTCTL_CSRST (1u << 0)
#define GRSTCTL_RXFFLSH (1u << 4)
#define GRSTCTL_TXFFLSH (1u << 5)
#define GRSTCTL_TXFNUM_ALL (0x10u << 6)
#define GRSTCTL_AHBIDL (1u << 31)
#define GINT_CMOD (1u << 0)
#define GINT_RXFLVL (1u << 4)
#define GINT_USBSUSP (1u << 11)
#define GINT_USBRST (1u << 12)
#define GINT_ENUMDNE (1u << 13)
#define GINT_IEPINT (1u << 18)
#define GINT_OEPINT (1u << 19)
#define GINT_WKUPINT (1u << 31)
#define GCCFG_PWRDWN (1u << 16)
#define GCCFG_NOVBUSSENS (1u << 21)
#define DCFG_DSPD_FULL 0x3u
#define DCFG_DAD_SHIFT 4u
#define DCFG_DAD_MASK (0x7Fu << 4)
#define DCTL_RWUSIG (1u << 0)
#define DCTL_SDIS (1u << 1)
#define DCTL_CGINAK (1u << 8)
#define EPCTL_USBAEP (1u << 15)
#define EPCTL_EPTYP_SHIFT 18u
#define EPCTL_STALL (1u << 21)
#define EPCTL_TXFNUM_SHIFT 22u
#define EPCTL_CNAK (1u << 26)
#define EPCTL_SNAK (1u << 27)
#define EPCTL_SD0PID (1u << 28)
#define EPCTL_EPDIS (1u << 30)
#define EPCTL_EPENA (1u << 31)
#define EPINT_XFRC (1u << 0)
#define DOEPINT_STUP (1u << 3)
#define EPTSIZ_PKTCNT_1 (1u << 19)
#define DOEPTSIZ0_STUPCNT_3 (3u << 29)
#define RXSTS_EPNUM_MASK 0xFu
#define RXSTS_BCNT_SHIFT 4u
#define RXSTS_BCNT_MASK 0x7FFu
#define RXSTS_PKTSTS_SHIFT 17u
#define RXSTS_PKTSTS_MASK 0xFu
#define RXSTS_OUT_DATA 2u
#define RXSTS_SETUP_DATA 6u

#define RCC_AHB2ENR_OTGFSEN (1u << 7)
#define OTG_IRQ 67u     // RM0090 table 61; isr_otg_fs is that slot in isr.h
#define OTG_IRQ_PRIO 8u // below the bus UART, the ADC DMA and the wake-up timer
#define OTG_GPIO_AF10 10u
#define OTG_EPS 4u // endpoints the OTG FS core has, EP0 included
#define OTG_POLLS 200000u
#define OTG_IRQ_UNMASK() (NVIC_ISER(OTG_IRQ >> 5) = 1u << (OTG_IRQ & 31u))
#define STM32_UID_ADDR 0x1FFF7A10u // 96-bit unique device ID (RM0090 39.1)

// FIFO RAM is 1.25 KB = 320 words. RX: 10 words for SETUPs and status
// entries plus a 64-byte packet (17 words) with room for a few more packets
// queued. TX: EP0 needs at least 16 words; one packet per IN endpoint at a time.
#define FIFO_RX_W 128u
#define FIFO_TX0_W 32u
#define FIFO_TX1_W 16u  // notification endpoint
#define FIFO_TX2_W 128u // bulk IN
_Static_assert(FIFO_RX_W + FIFO_TX0_W + FIFO_TX1_W + FIFO_TX2_W <= 320u, "OTG FS FIFO RAM");
_Static_assert(FIFO_TX2_W * 4u >= USB_CDC_BULK_SIZE_B, "bulk IN FIFO holds a packet");

static usb_dev_t *g_dev;
static uint8_t g_setup[8];
static uint8_t g_out_buf[OTG_EPS][64];
static uint16_t g_out_len_B[OTG_EPS];
static bool g_out_ready[OTG_EPS];

// Bounded waits: a core that never answers leaves USB dead, not the board hung.
static bool otg_wait(volatile uint32_t *reg, uint32_t mask, uint32_t want)
{
    for (uint32_t i = 0u; i < OTG_POLLS; i++) {
        if ((*reg & mask) == want) {
            return true;
        }
    }
    return false;
}

static bool otg_wait_clear(volatile uint32_t *reg, uint32_t mask)
{
    return otg_wait(reg, mask, 0u);
}

static void otg_flush_tx(uint32_t txfnum_field)
{
    OTG_GRSTCTL = GRSTCTL_TXFFLSH | txfnum_field;
    (void)otg_wait_clear(&OTG_GRSTCTL, GRSTCTL_TXFFLSH);
}

// EP0 OUT: STUPCNT = 3 lets the core take back-to-back SETUPs whatever the
// stage. enable sets EPENA; cnak also lets OUT data in (otherwise it is NAKed,
// SETUPs are accepted regardless).
static void otg_ep0_out_prime(uint32_t xfer_B, bool enable, bool cnak)
{
    OTG_DOEPTSIZ(0u) = DOEPTSIZ0_STUPCNT_3 | EPTSIZ_PKTCNT_1 | xfer_B;
    if (enable) {
        OTG_DOEPCTL(0u) |= EPCTL_EPENA | (cnak ? EPCTL_CNAK : 0u);
    }
}

static void otg_set_address(void *ctx, uint8_t addr)
{
    (void)ctx;
    // OTG applies DAD only after the status stage of SET_ADDRESS completes on its own.
    OTG_DCFG = (OTG_DCFG & ~DCFG_DAD_MASK) | ((uint32_t)addr << DCFG_DAD_SHIFT);
}

static void otg_ep_open(void *ctx, uint8_t ep_addr, usb_ep_type_t type, uint16_t max_packet_B)
{
    (void)ctx;
    uint32_t n = ep_addr & 0x7Fu;
    uint32_t ctl = (uint32_t)max_packet_B | ((uint32_t)type << EPCTL_EPTYP_SHIFT) | EPCTL_SD0PID |
                   EPCTL_USBAEP;
    if ((ep_addr & 0x80u) != 0u) {
        OTG_DIEPCTL(n) = ctl | (n << EPCTL_TXFNUM_SHIFT) | EPCTL_SNAK;
        OTG_DAINTMSK |= 1u << n;
    } else {
        OTG_DOEPCTL(n) = ctl | EPCTL_SNAK;
        OTG_DAINTMSK |= 1u << (16u + n);
    }
}

static void otg_ep_stall(void *ctx, uint8_t ep_addr)
{
    (void)ctx;
    uint32_t n = ep_addr & 0x7Fu;
    if ((ep_addr & 0x80u) != 0u) {
        uint32_t ctl = OTG_DIEPCTL(n);
        // A packet waiting in the FIFO would go out after the stall is cleared: drop it.
        OTG_DIEPCTL(n) = ctl | EPCTL_STALL | (((ctl & EPCTL_EPENA) != 0u) ? EPCTL_EPDIS : 0u);
        otg_flush_tx(n << 6);
    } else {
        OTG_DOEPCTL(n) |= EPCTL_STALL;
    }
}

static void otg_ep_unstall(void *ctx, uint8_t ep_addr)
{
    (void)ctx;
    uint32_t n = ep_addr & 0x7Fu;
    if ((ep_addr & 0x80u) != 0u) {
        OTG_DIEPCTL(n) = (OTG_DIEPCTL(n) & ~EPCTL_STALL) | EPCTL_SD0PID;
    } else {
        OTG_DOEPCTL(n) = (OTG_DOEPCTL(n) & ~EPCTL_STALL) | EPCTL_SD0PID;
    }
}

static void otg_ep_in(void *ctx, uint8_t ep_addr, const uint8_t *data, uint16_t n_B)
{
    (void)ctx;
    uint32_t n = ep_addr & 0x7Fu;
    OTG_DIEPTSIZ(n) = EPTSIZ_PKTCNT_1 | n_B;
    OTG_DIEPCTL(n) |= EPCTL_EPENA | EPCTL_CNAK;
    // The FIFO is empty (one packet in flight at a time) and sized for a packet,
    // so the words can go in without checking DTXFSTS.
    for (uint16_t i = 0u; i < n_B; i = (uint16_t)(i + 4u)) {
        uint32_t w = 0u;
        for (uint16_t b = 0u; b < 4u && i + b < n_B; b++) {
            w |= (uint32_t)data[i + b] << (8u * b);
        }
        OTG_FIFO(n) = w;
    }
}

static void otg_ep_out_arm(void *ctx, uint8_t ep_addr, uint16_t max_B)
{
    (void)ctx;
    (void)
        max_B; // OUT transfer sizes must be whole packets (RM0090 34.17.6): always one 64 B packet
    uint32_t n = ep_addr & 0x7Fu;
    g_out_ready[n] = false;
    if (n == 0u) {
        otg_ep0_out_prime(USB_EP0_SIZE_B, true, true);
    } else {
        OTG_DOEPTSIZ(n) = EPTSIZ_PKTCNT_1 | USB_CDC_BULK_SIZE_B;
        OTG_DOEPCTL(n) |= EPCTL_EPENA | EPCTL_CNAK;
    }
}

static const usb_dcd_ops_t otg_ops = {
    .set_address = otg_set_address,
    .ep_open = otg_ep_open,
    .ep_stall = otg_ep_stall,
    .ep_unstall = otg_ep_unstall,
    .ep_in = otg_ep_in,
    .ep_out_arm = otg_ep_out_arm,
};

static void otg_fifo_read(uint8_t *dst, uint32_t n_B, uint32_t keep_B)
{
    for (uint32_t i = 0u; i < n_B; i += 4u) {
        uint32_t w = OTG_FIFO(0u); // every OUT endpoint pops from the one RX FIFO
        for (uint32_t b = 0u; b < 4u && i + b < n_B; b++) {
            if (i + b < keep_B) {
                dst[i + b] = (uint8_t)(w >> (8u * b));
            }
        }
    }
}

static void otg_bus_reset(void)
{
    OTG_DCTL &= ~DCTL_RWUSIG;
    otg_flush_tx(GRSTCTL_TXFNUM_ALL);
    for (uint32_t n = 0u; n < OTG_EPS; n++) {
        OTG_DIEPINT(n) = 0xFFFFFFFFu;
        OTG_DOEPINT(n) = 0xFFFFFFFFu;
        OTG_DOEPCTL(n) |= EPCTL_SNAK;
        if (n != 0u) {
            OTG_DIEPCTL(n) = 0u;
            OTG_DOEPCTL(n) = 0u;
        }
        g_out_ready[n] = false;
    }
    OTG_DAINTMSK = (1u << 0) | (1u << 16);
    OTG_DOEPMSK = EPINT_XFRC | DOEPINT_STUP;
    OTG_DIEPMSK = EPINT_XFRC;
    OTG_DCFG &= ~DCFG_DAD_MASK;
    otg_ep0_out_prime(3u * 8u, true, false);
    usb_dcd_reset(g_dev);
}

static void otg_rx_level(void)
{
    uint32_t sts = OTG_GRXSTSP;
    uint32_t ep = sts & RXSTS_EPNUM_MASK;
    uint32_t bcnt = (sts >> RXSTS_BCNT_SHIFT) & RXSTS_BCNT_MASK;
    uint32_t kind = (sts >> RXSTS_PKTSTS_SHIFT) & RXSTS_PKTSTS_MASK;
    if (ep >= OTG_EPS) {
        otg_fifo_read(g_out_buf[0], bcnt, 0u); // not ours: drain and forget
    } else if (kind == RXSTS_SETUP_DATA) {
        otg_fifo_read(g_setup, bcnt, sizeof g_setup);
    } else if (kind == RXSTS_OUT_DATA) {
        otg_fifo_read(g_out_buf[ep], bcnt, sizeof g_out_buf[ep]);
        g_out_len_B[ep] = (uint16_t)((bcnt < sizeof g_out_buf[ep]) ? bcnt : sizeof g_out_buf[ep]);
        g_out_ready[ep] = true;
    }
}

static void otg_out_endpoints(uint32_t bits)
{
    for (uint32_t n = 0u; n < OTG_EPS; n++) {
        if ((bits & (1u << n)) == 0u) {
            continue;
        }
        uint32_t flags = OTG_DOEPINT(n);
        OTG_DOEPINT(n) = flags;
        if ((flags & EPINT_XFRC) != 0u && g_out_ready[n]) {
            g_out_ready[n] = false;
            usb_dcd_out(g_dev, (uint8_t)n, g_out_buf[n], g_out_len_B[n]);
        }
        if (n == 0u && (flags & DOEPINT_STUP) != 0u) {
            otg_ep0_out_prime(3u * 8u, false, false);
            usb_dcd_setup(g_dev, g_setup);
        }
    }
}

static void otg_in_endpoints(uint32_t bits)
{
    for (uint32_t n = 0u; n < OTG_EPS; n++) {
        if ((bits & (1u << n)) == 0u) {
            continue;
        }
        uint32_t flags = OTG_DIEPINT(n);
        OTG_DIEPINT(n) = flags;
        if ((flags & EPINT_XFRC) != 0u) {
            usb_dcd_in_done(g_dev, (uint8_t)(0x80u | n));
        }
    }
}

void isr_otg_fs(void)
{
    board_wake_signal(); // bytes in or room out: the superloop must not sleep past them
    uint32_t sts = OTG_GINTSTS & OTG_GINTMSK;
    if ((sts & GINT_USBRST) != 0u) {
        OTG_GINTSTS = GINT_USBRST;
        otg_bus_reset();
    }
    if ((sts & GINT_ENUMDNE) != 0u) {
        OTG_GINTSTS = GINT_ENUMDNE;
        OTG_DIEPCTL(0u) &= ~0x3u; // MPSIZ 0 = 64-byte EP0 packets
        OTG_DCTL |= DCTL_CGINAK;
    }
    while ((OTG_GINTSTS & GINT_RXFLVL) != 0u) {
        otg_rx_level();
    }
    if ((sts & GINT_OEPINT) != 0u) {
        otg_out_endpoints(OTG_DAINT >> 16);
    }
    if ((sts & GINT_IEPINT) != 0u) {
        otg_in_endpoints(OTG_DAINT & 0xFFFFu);
    }
    if ((sts & GINT_USBSUSP) != 0u) {
        OTG_GINTSTS = GINT_USBSUSP;
        usb_dcd_suspend(g_dev);
    }
    if ((sts & GINT_WKUPINT) != 0u) {
        OTG_GINTSTS = GINT_WKUPINT;
        usb_dcd_resume(g_dev);
    }
}

static void otg_core_setup(void)
{
    (void)otg_wait(&OTG_GRSTCTL, GRSTCTL_AHBIDL, GRSTCTL_AHBIDL);
    OTG_GRSTCTL = GRSTCTL_CSRST;
    (void)otg_wait_clear(&OTG_GRSTCTL, GRSTCTL_CSRST);
    // No VBUS sensing (PA9 is the servo bus); the transceiver powered up.
    OTG_GCCFG = GCCFG_PWRDWN | GCCFG_NOVBUSSENS;
    // Device mode forced; turnaround 6 PHY clocks, right for HCLK >= 32 MHz (RM0090 34.16.2).
    OTG_GUSBCFG = (OTG_GUSBCFG & ~GUSBCFG_TRDT_MASK) | GUSBCFG_FDMOD | (6u << GUSBCFG_TRDT_SHIFT);
    // The mode switch takes up to 25 ms; CMOD reads 0 once the core is a device.
    (void)otg_wait_clear(&OTG_GINTSTS, GINT_CMOD);
    OTG_PCGCCTL = 0u;
    OTG_DCFG = DCFG_DSPD_FULL;

    OTG_GRXFSIZ = FIFO_RX_W;
    OTG_DIEPTXF0 = (FIFO_TX0_W << 16) | FIFO_RX_W;
    OTG_DIEPTXF(1u) = (FIFO_TX1_W << 16) | (FIFO_RX_W + FIFO_TX0_W);
    OTG_DIEPTXF(2u) = (FIFO_TX2_W << 16) | (FIFO_RX_W + FIFO_TX0_W + FIFO_TX1_W);
    otg_flush_tx(GRSTCTL_TXFNUM_ALL);
    OTG_GRSTCTL = GRSTCTL_RXFFLSH;
    (void)otg_wait_clear(&OTG_GRSTCTL, GRSTCTL_RXFFLSH);

    OTG_DIEPMSK = 0u;
    OTG_DOEPMSK = 0u;
    OTG_DAINTMSK = 0u;
    OTG_GINTSTS = 0xFFFFFFFFu;
    OTG_GINTMSK = GINT_USBRST | GINT_ENUMDNE | GINT_RXFLVL | GINT_OEPINT | GINT_IEPINT |
                  GINT_USBSUSP | GINT_WKUPINT;
    OTG_GAHBCFG = GAHBCFG_GINTMSK;
    (void)OTG_GOTGCTL;
}

bool usb_otgfs_init(usb_dev_t *dev)
{
    if (clock_info()->src != CLOCK_SRC_HSE_PLL) {
        return false;
    }
    uint8_t uid[12];
    for (uint32_t i = 0u; i < sizeof uid; i++) {
        uid[i] = *(const volatile uint8_t *)(uintptr_t)(STM32_UID_ADDR + i);
    }
    usb_dev_init(dev, &otg_ops, NULL, uid, sizeof uid);
    g_dev = dev;

    gpio_a_alternate(11u, OTG_GPIO_AF10, false);
    gpio_a_alternate(12u, OTG_GPIO_AF10, false);
    RCC->ahb2enr |= RCC_AHB2ENR_OTGFSEN;
    (void)RCC->ahb2enr; // the enable must land before the first OTG access

    otg_core_setup();
    nvic_enable(OTG_IRQ, OTG_IRQ_PRIO);
    OTG_DCTL &= ~DCTL_SDIS; // D+ pull-up on: the host sees us
    return true;
}

size_t usb_otgfs_write(const uint8_t *bytes, size_t n_B)
{
    if (g_dev == NULL) {
        return 0u;
    }
    nvic_disable(OTG_IRQ);
    size_t n = usb_cdc_write(g_dev, bytes, n_B);
    OTG_IRQ_UNMASK(); // not nvic_enable(): that would also clear a pending request
    return n;
}

size_t usb_otgfs_read(uint8_t *buf, size_t max_B)
{
    if (g_dev == NULL) {
        return 0u;
    }
    nvic_disable(OTG_IRQ);
    size_t n = usb_cdc_read(g_dev, buf, max_B);
    OTG_IRQ_UNMASK(); // not nvic_enable(): that would also clear a pending request
    return n;
}

size_t usb_otgfs_rx_pending(void)
{
    if (g_dev == NULL) {
        return 0u;
    }
    nvic_disable(OTG_IRQ);
    size_t n = usb_cdc_rx_pending(g_dev);
    OTG_IRQ_UNMASK();
    return n;
}

bool usb_otgfs_connected(void)
{
    return g_dev != NULL && usb_cdc_connected(g_dev);
}
