/* SPDX-License-Identifier: Apache-2.0 */
/* Stop signals: blocked before threads exist, taken by one sigwait() thread or a signalfd. */
#include "tb/svc.h"

#include <errno.h>
#include <string.h>
#include <sys/signalfd.h>
#include <unistd.h>

int tb_svc_sig_block(struct tb_svc_sig *s, int *err)
{
  if (!s)
    return TB_EINVAL;
  memset(s, 0, sizeof *s);
  atomic_init(&s->closing, false);
  atomic_init(&s->signo, 0);
  sigemptyset(&s->set);
  sigaddset(&s->set, SIGINT);
  sigaddset(&s->set, SIGTERM);
  int e = pthread_sigmask(SIG_BLOCK, &s->set, NULL);
  if (err)
    *err = e;
  return e == 0 ? TB_OK : TB_EIO;
}

static void *signal_thread(void *arg)
{
  struct tb_svc_sig *s = arg;
  int signo = 0;
  /* One signal, then the thread ends. tb_svc_sig_stop() wakes it with a SIGTERM of its
   * own after setting closing: that one is no stop. */
  if (sigwait(&s->set, &signo) == 0 && !atomic_load(&s->closing)) {
    atomic_store(&s->signo, signo);
    if (s->notify)
      s->notify(s->arg, signo);
  }
  return NULL;
}

int tb_svc_sig_start(struct tb_svc_sig *s, void (*notify)(void *arg, int signo), void *arg,
                     int *err)
{
  if (err)
    *err = 0;
  if (!s || s->started)
    return TB_EINVAL;
  s->notify = notify;
  s->arg = arg;
  int e = pthread_create(&s->thread, NULL, signal_thread, s);
  if (err)
    *err = e;
  if (e != 0)
    return TB_EIO;
  s->started = true;
  return TB_OK;
}

void tb_svc_sig_stop(struct tb_svc_sig *s)
{
  if (!s || !s->started)
    return;
  atomic_store(&s->closing, true);
  /* The thread may have ended already (it took a signal): it is joinable until joined, so
   * the id is still valid and the signal, if it arrives, goes with the thread. */
  (void)pthread_kill(s->thread, SIGTERM);
  (void)pthread_join(s->thread, NULL);
  s->started = false;
}

int tb_svc_sig_signo(struct tb_svc_sig *s)
{
  return s ? atomic_load(&s->signo) : 0;
}

int tb_svc_sig_take(struct tb_svc_sig *s)
{
  return s ? atomic_exchange(&s->signo, 0) : 0;
}

int tb_svc_sig_exit_code(struct tb_svc_sig *s, int code)
{
  int signo = tb_svc_sig_signo(s);
  return signo != 0 && code == 0 ? 128 + signo : code;
}

int tb_svc_sig_fd(struct tb_svc_sig *s, int *fd, int *err)
{
  if (err)
    *err = 0;
  if (!s || !fd)
    return TB_EINVAL;
  *fd = signalfd(-1, &s->set, SFD_CLOEXEC | SFD_NONBLOCK);
  if (*fd < 0) {
    if (err)
      *err = errno;
    return TB_EIO;
  }
  return TB_OK;
}

int tb_svc_sig_fd_read(struct tb_svc_sig *s, int fd)
{
  struct signalfd_siginfo si;
  if (!s || read(fd, &si, sizeof si) != (ssize_t)sizeof si)
    return 0;
  int signo = (int)si.ssi_signo;
  atomic_store(&s->signo, signo);
  return signo;
}
