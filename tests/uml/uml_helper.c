/* SPDX-License-Identifier: Apache-2.0 */
/* tb_uml_helper: kernel module loading and power-off for the User-Mode Linux test guest. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include <sys/reboot.h>
#include <sys/syscall.h>

/* The host has no kmod (insmod, modprobe): finit_module(2) on each file does the job.
 * A module that is already loaded (EEXIST) counts as loaded. */
static int load_modules(int n, char **paths)
{
  for (int i = 0; i < n; i++) {
    int fd = open(paths[i], O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      fprintf(stderr, "tb_uml_helper: %s: %s\n", paths[i], strerror(errno));
      return 1;
    }
    long r = syscall(SYS_finit_module, fd, "", 0);
    int e = errno;
    (void)close(fd);
    if (r != 0 && e != EEXIST) {
      fprintf(stderr, "tb_uml_helper: finit_module %s: %s\n", paths[i], strerror(e));
      return 1;
    }
  }
  return 0;
}

static void usage(FILE *to)
{
  fprintf(to, "usage: tb_uml_helper insmod MODULE.ko...\n"
              "       tb_uml_helper poweroff\n"
              "Loads kernel modules with finit_module(2), or syncs and powers the machine off\n"
              "with reboot(RB_POWER_OFF). Meant for the init script of a User-Mode Linux\n"
              "guest (tests/uml/uml-init.sh); poweroff needs to run as root (PID 1's user).\n");
}

int main(int argc, char **argv)
{
  if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    usage(stdout);
    return 0;
  }
  if (argc >= 3 && strcmp(argv[1], "insmod") == 0) {
    return load_modules(argc - 2, argv + 2);
  }
  if (argc == 2 && strcmp(argv[1], "poweroff") == 0) {
    sync();
    if (reboot(RB_POWER_OFF) != 0) {
      fprintf(stderr, "tb_uml_helper: reboot(RB_POWER_OFF): %s\n", strerror(errno));
      return 1;
    }
    return 0;
  }
  usage(stderr);
  return 2;
}
