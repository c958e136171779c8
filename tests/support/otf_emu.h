/* Starting and stopping otf-emu from a driver test: the emulator runs as a child process
 * on a pseudo-terminal linked at a fresh path, so the driver goes through its real serial
 * code. OTF_EMU_PATH is the built otf-emu (set by tests/CMakeLists.txt). */
#ifndef OTF_EMU_H
#define OTF_EMU_H

#include <check.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

typedef struct otf_emu {
    pid_t pid;
    char link[128];
    char uri[192];
} otf_emu;

/* Starts `otf-emu protocol --link <fresh path> args...` (args ends with NULL) and waits,
 * at most 5 s, for the link to appear. uri_params is appended to the URI ("" or "?..."). */
static inline void otf_emu_start(otf_emu *emu, const char *protocol, const char *uri_params,
                                 const char *const *args) {
    static int serial = 0;
    const char *argv[32];
    int n = 0, i;
    struct stat st;
    snprintf(emu->link, sizeof emu->link, "/tmp/otf-emu-%d-%d", (int)getpid(), serial++);
    snprintf(emu->uri, sizeof emu->uri, "%s://%s%s", protocol, emu->link, uri_params);
    unlink(emu->link);
    argv[n++] = OTF_EMU_PATH;
    argv[n++] = protocol;
    argv[n++] = "--link";
    argv[n++] = emu->link;
    argv[n++] = "--lifetime-s";
    argv[n++] = "60";
    for (i = 0; args != NULL && args[i] != NULL && n < 31; ++i) argv[n++] = args[i];
    argv[n] = NULL;
    ck_assert_int_eq(posix_spawn(&emu->pid, OTF_EMU_PATH, NULL, NULL, (char *const *)argv,
                                 environ), 0);
    for (i = 0; i < 500 && lstat(emu->link, &st) != 0; ++i) {
        struct timespec ten_ms = {0, 10000000};
        nanosleep(&ten_ms, NULL);
    }
    ck_assert_msg(lstat(emu->link, &st) == 0, "otf-emu did not create %s", emu->link);
}

static inline void otf_emu_stop(otf_emu *emu) {
    int status;
    kill(emu->pid, SIGTERM);
    waitpid(emu->pid, &status, 0);
    unlink(emu->link);
}

#endif /* OTF_EMU_H */
