/* A stand-in for comedilib's libcomedi.so.0, built by the tests: the calls the comedi:
 * detector uses (docs/protocols/comedi.md), with their declarations from comedilib.h so
 * the signatures cannot drift, answering as a card configured with the kernel's
 * comedi_test driver would: /dev/comedi0 (any other path is missing, /dev/comedi-denied
 * is not permitted), subdevice 0 analog input (8 channels, maxdata 0xffff, ranges
 * [-10, 10] V and [-5, 5] V, SDF_READABLE | SDF_GROUND | SDF_CMD_READ), subdevice 1
 * analog output. Each channel reads a raw value a test sets (fake_comedi_set_raw; default
 * 0x8000 + 0x1000 * channel); controls reached with dlsym make the card fail or hang
 * after a number of reads, and a log of the calls received (fake_comedi_calls) lets a test
 * hold their order to the page's rows. comedi_to_phys follows comedilib's lib/range.c. */
#include <comedi_errno.h>
#include <comedilib.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <string.h>
#include <time.h>

#define FAKE_CHANNELS 8u

struct comedi_t_struct {
    int open;
};

static struct comedi_t_struct card;
static __thread int last_errno;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static lsampl_t raw_value[FAKE_CHANNELS] = {0x8000, 0x9000, 0xa000, 0xb000, 0xc000, 0xd000, 0xe000, 0xf000};
static long reads, fail_after = -1, hang_after = -1;
static unsigned hang_ms, last_delay_ns;
static comedi_range ranges[2] = {{-10.0, 10.0, UNIT_volt}, {-5.0, 5.0, UNIT_volt}};

/* The calls received, one name a line, up to the buffer's size. */
static char call_log[4096];
static size_t call_log_used;

static void log_call(const char *name) {
    size_t n = strlen(name);
    pthread_mutex_lock(&lock);
    if (call_log_used + n + 1 < sizeof call_log) {
        memcpy(call_log + call_log_used, name, n);
        call_log_used += n;
        call_log[call_log_used++] = '\n';
        call_log[call_log_used] = '\0';
    }
    pthread_mutex_unlock(&lock);
}

/* Controls. */
/* A copy taken under the lock: the handle's I/O thread may be logging its reads. */
const char *fake_comedi_calls(void) {
    static char copy[sizeof call_log];
    pthread_mutex_lock(&lock);
    memcpy(copy, call_log, call_log_used + 1);
    pthread_mutex_unlock(&lock);
    return copy;
}
void fake_comedi_clear_calls(void) {
    pthread_mutex_lock(&lock);
    call_log_used = 0;
    call_log[0] = '\0';
    pthread_mutex_unlock(&lock);
}
void fake_comedi_set_raw(unsigned channel, unsigned raw) {
    pthread_mutex_lock(&lock);
    if (channel < FAKE_CHANNELS) raw_value[channel] = raw;
    pthread_mutex_unlock(&lock);
}
/* After n more reads every read fails with EIO (the card unplugged); -1: never. */
void fake_comedi_fail_after(long n) {
    pthread_mutex_lock(&lock);
    fail_after = n < 0 ? -1 : reads + n;
    pthread_mutex_unlock(&lock);
}
/* After n more reads every read first sleeps ms milliseconds (a driver stuck waiting). */
void fake_comedi_hang_after(long n, unsigned ms) {
    pthread_mutex_lock(&lock);
    hang_after = n < 0 ? -1 : reads + n;
    hang_ms = ms;
    pthread_mutex_unlock(&lock);
}
/* The settling time of the last comedi_data_read_delayed (0 after comedi_data_read). */
unsigned fake_comedi_last_delay_ns(void) {
    unsigned ns;
    pthread_mutex_lock(&lock);
    ns = last_delay_ns;
    pthread_mutex_unlock(&lock);
    return ns;
}
long fake_comedi_reads(void) {
    long n;
    pthread_mutex_lock(&lock);
    n = reads;
    pthread_mutex_unlock(&lock);
    return n;
}

static int fail(int code) {
    last_errno = code;
    return -1;
}

static lsampl_t fail_maxdata(int code) {
    last_errno = code;
    return 0;
}

static int valid_subdevice(comedi_t *it, unsigned int subdevice) {
    return it == &card && card.open && subdevice < 2;
}

comedi_t *comedi_open(const char *fn) {
    log_call("comedi_open");
    if (fn != NULL && strcmp(fn, "/dev/comedi0") == 0) {
        card.open = 1;
        return &card;
    }
    last_errno = fn != NULL && strcmp(fn, "/dev/comedi-denied") == 0 ? EACCES : ENOENT;
    return NULL;
}

int comedi_close(comedi_t *it) {
    log_call("comedi_close");
    if (it != &card || !card.open) return fail(EBAD_CT);
    card.open = 0;
    return 0;
}

int comedi_errno(void) {
    log_call("comedi_errno");
    return last_errno;
}

const char *comedi_strerror(int errnum) {
    log_call("comedi_strerror");
    switch (errnum) {
        case EINVAL_SUBD: return "Invalid subdevice";
        case EINVAL_CHAN: return "Invalid channel";
        case EBAD_CT: return "Bad comedi_t structure";
    }
    return strerror(errnum);
}

const char *comedi_get_driver_name(comedi_t *it) {
    log_call("comedi_get_driver_name");
    return it == &card ? "comedi_test" : NULL;
}
const char *comedi_get_board_name(comedi_t *it) {
    log_call("comedi_get_board_name");
    return it == &card ? "comedi_test" : NULL;
}

int comedi_get_n_subdevices(comedi_t *it) {
    log_call("comedi_get_n_subdevices");
    return it == &card && card.open ? 2 : fail(EBAD_CT);
}

int comedi_find_subdevice_by_type(comedi_t *it, int type, unsigned int subd) {
    log_call("comedi_find_subdevice_by_type");
    if (it != &card) return fail(EBAD_CT);
    if (type == COMEDI_SUBD_AI && subd == 0) return 0;
    if (type == COMEDI_SUBD_AO && subd <= 1) return 1;
    return fail(ENODEV);
}

int comedi_get_subdevice_type(comedi_t *it, unsigned int subdevice) {
    log_call("comedi_get_subdevice_type");
    if (!valid_subdevice(it, subdevice)) return fail(EINVAL_SUBD);
    return subdevice == 0 ? COMEDI_SUBD_AI : COMEDI_SUBD_AO;
}

int comedi_get_subdevice_flags(comedi_t *it, unsigned int subdevice) {
    log_call("comedi_get_subdevice_flags");
    if (!valid_subdevice(it, subdevice)) return fail(EINVAL_SUBD);
    return subdevice == 0 ? (SDF_READABLE | SDF_GROUND | SDF_CMD_READ) : (SDF_WRITABLE | SDF_GROUND);
}

int comedi_get_n_channels(comedi_t *it, unsigned int subdevice) {
    log_call("comedi_get_n_channels");
    if (!valid_subdevice(it, subdevice)) return fail(EINVAL_SUBD);
    return (int)FAKE_CHANNELS;
}

lsampl_t comedi_get_maxdata(comedi_t *it, unsigned int subdevice, unsigned int chan) {
    log_call("comedi_get_maxdata");
    if (!valid_subdevice(it, subdevice)) return fail_maxdata(EINVAL_SUBD);
    if (chan >= FAKE_CHANNELS) return fail_maxdata(EINVAL_CHAN);
    return 0xffff;
}

int comedi_get_n_ranges(comedi_t *it, unsigned int subdevice, unsigned int chan) {
    log_call("comedi_get_n_ranges");
    if (!valid_subdevice(it, subdevice)) return fail(EINVAL_SUBD);
    if (chan >= FAKE_CHANNELS) return fail(EINVAL_CHAN);
    return 2;
}

comedi_range *comedi_get_range(comedi_t *it, unsigned int subdevice, unsigned int chan, unsigned int range) {
    log_call("comedi_get_range");
    if (!valid_subdevice(it, subdevice) || chan >= FAKE_CHANNELS || range >= 2) {
        last_errno = EINVAL;
        return NULL;
    }
    return &ranges[range];
}

static int read_sample(comedi_t *it, unsigned int subd, unsigned int chan, unsigned int range, lsampl_t *data,
                       unsigned int delay_ns) {
    long n;
    int failing, hanging;
    unsigned ms;
    if (!valid_subdevice(it, subd)) return fail(EINVAL_SUBD);
    if (chan >= FAKE_CHANNELS) return fail(EINVAL_CHAN);
    if (range >= 2) return fail(EINVAL);
    pthread_mutex_lock(&lock);
    n = reads++;
    last_delay_ns = delay_ns;
    failing = fail_after >= 0 && n >= fail_after;
    hanging = hang_after >= 0 && n >= hang_after;
    ms = hang_ms;
    *data = raw_value[chan];
    pthread_mutex_unlock(&lock);
    if (hanging) {
        struct timespec pause;
        pause.tv_sec = (time_t)(ms / 1000u);
        pause.tv_nsec = (long)(ms % 1000u) * 1000000L;
        nanosleep(&pause, NULL);
    }
    if (failing) return fail(EIO);
    return 1;
}

int comedi_data_read(comedi_t *it, unsigned int subd, unsigned int chan, unsigned int range, unsigned int aref,
                     lsampl_t *data) {
    log_call("comedi_data_read");
    (void)aref;
    return read_sample(it, subd, chan, range, data, 0);
}

int comedi_data_read_delayed(comedi_t *it, unsigned int subd, unsigned int chan, unsigned int range,
                             unsigned int aref, lsampl_t *data, unsigned int nano_sec) {
    log_call("comedi_data_read_delayed");
    struct timespec pause;
    (void)aref;
    pause.tv_sec = (time_t)(nano_sec / 1000000000u);
    pause.tv_nsec = (long)(nano_sec % 1000000000u);
    nanosleep(&pause, NULL);
    return read_sample(it, subd, chan, range, data, nano_sec);
}

/* comedilib lib/range.c: linear, NaN at the ends (the default out-of-range behaviour). */
double comedi_to_phys(lsampl_t data, comedi_range *rng, lsampl_t maxdata) {
    log_call("comedi_to_phys");
    double x;
    if (rng == NULL || maxdata == 0) return NAN;
    if (data == 0 || data >= maxdata) return NAN;
    x = (double)data / (double)maxdata;
    return x * (rng->max - rng->min) + rng->min;
}
