/* SPDX-License-Identifier: Apache-2.0 */
/* The bench's DDS participants: secured with Cyclone's builtin DDS Security plugins from the
 * files tb-security makes, or, asked for explicitly, insecure with a warning (docs/security.md). */
#include "tb/topics.h"

#include <errno.h>
#include <limits.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef TB_SECURITY_DEFAULT_DIR
#define TB_SECURITY_DEFAULT_DIR "/etc/trackbench/security"
#endif
#ifndef TB_DDS_SECURITY_LIBDIR
#define TB_DDS_SECURITY_LIBDIR ""
#endif

static bool insecure_asked;

void tb_topic_set_insecure(void)
{
  insecure_asked = true;
}

bool tb_topic_insecure(void)
{
  const char *env = getenv("TB_INSECURE");
  return insecure_asked || (env && *env && strcmp(env, "0") != 0);
}

const char *tb_topic_security_dir(void)
{
  const char *env = getenv("TB_SECURITY_DIR");
  return env && *env ? env : TB_SECURITY_DEFAULT_DIR;
}

const char *tb_topic_identity(const char *identity)
{
  const char *env = getenv("TB_SECURITY_IDENTITY");
  return env && *env ? env : identity;
}

/* "file:" + the absolute path of dir/rel, or an empty string when the file is not readable. */
static bool file_uri(char *out, size_t n, const char *dir, const char *rel)
{
  char path[PATH_MAX], abs[PATH_MAX];
  errno = 0;
  int len = snprintf(path, sizeof path, "%s/%s", dir, rel);
  if (len < 0 || (size_t)len >= sizeof path || access(path, R_OK) != 0 || !realpath(path, abs))
    return false;
  len = snprintf(out, n, "file:%s", abs);
  return len > 0 && (size_t)len < n;
}

/* The plugin library of Cyclone's builtin plugin name ("auth", "ac", "crypto"). */
static void plugin_path(char *out, size_t n, const char *name)
{
  const char *env = getenv("TB_DDS_SECURITY_LIBDIR");
  const char *dir = env && *env ? env : TB_DDS_SECURITY_LIBDIR;
  if (*dir)
    snprintf(out, n, "%s/libdds_security_%s.so", dir, name);
  else
    snprintf(out, n, "dds_security_%s", name); /* Cyclone's own search (its libdir) */
}

static dds_entity_t insecure_participant(dds_domainid_t domain)
{
  fprintf(stderr,
          "%s: WARNING: DDS Security is OFF (TB_INSECURE / --insecure): any participant on this "
          "network can read the bench and command it; for development only\n",
          program_invocation_short_name);
  return dds_create_participant(domain, NULL, NULL);
}

dds_entity_t tb_topic_participant(dds_domainid_t domain, const char *identity)
{
  if (tb_topic_insecure())
    return insecure_participant(domain);
  const char *prog = program_invocation_short_name;
  const char *dir = tb_topic_security_dir();
  const char *id = tb_topic_identity(identity);
  if (!id || !*id || strchr(id, '/')) {
    fprintf(stderr, "%s: DDS Security: identity '%s' is no identity name\n", prog, id ? id : "");
    return DDS_RETCODE_BAD_PARAMETER;
  }
  enum { ID_CA, PERM_CA, GOV, CERT, KEY, PERM, N_FILES };
  static const char *const what[N_FILES] = {"identity CA", "permissions CA", "governance",
                                            "certificate", "private key",    "permissions"};
  char rel[N_FILES][128];
  snprintf(rel[ID_CA], sizeof rel[ID_CA], "ca/identity_ca.pem");
  snprintf(rel[PERM_CA], sizeof rel[PERM_CA], "ca/permissions_ca.pem");
  snprintf(rel[GOV], sizeof rel[GOV], "governance.p7s");
  snprintf(rel[CERT], sizeof rel[CERT], "identities/%.60s/cert.pem", id);
  snprintf(rel[KEY], sizeof rel[KEY], "identities/%.60s/key.pem", id);
  snprintf(rel[PERM], sizeof rel[PERM], "identities/%.60s/permissions.p7s", id);
  char uri[N_FILES][PATH_MAX + 8];
  for (int i = 0; i < N_FILES; i++) {
    if (!file_uri(uri[i], sizeof uri[i], dir, rel[i])) {
      fprintf(stderr,
              "%s: DDS Security: %s/%s (the %s of '%s'): %s; make the bench's files with "
              "tb-security and point TB_SECURITY_DIR at them, or run insecure for development "
              "(TB_INSECURE=1)\n",
              prog, dir, rel[i], what[i], id, strerror(errno ? errno : ENOENT));
      return DDS_RETCODE_PRECONDITION_NOT_MET;
    }
  }
  dds_qos_t *qos = dds_create_qos();
  if (!qos)
    return DDS_RETCODE_OUT_OF_RESOURCES;
  char lib[PATH_MAX];
  plugin_path(lib, sizeof lib, "auth");
  dds_qset_prop(qos, "dds.sec.auth.library.path", lib);
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  plugin_path(lib, sizeof lib, "crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", lib);
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  plugin_path(lib, sizeof lib, "ac");
  dds_qset_prop(qos, "dds.sec.access.library.path", lib);
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", uri[ID_CA]);
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", uri[CERT]);
  dds_qset_prop(qos, "dds.sec.auth.private_key", uri[KEY]);
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", uri[PERM_CA]);
  dds_qset_prop(qos, "dds.sec.access.governance", uri[GOV]);
  dds_qset_prop(qos, "dds.sec.access.permissions", uri[PERM]);
  dds_entity_t pp = dds_create_participant(domain, qos, NULL);
  dds_delete_qos(qos);
  if (pp < 0)
    fprintf(stderr,
            "%s: DDS Security refused identity '%s' of %s (%s): its certificate, permissions or "
            "the governance is invalid, expired or from another CA (tb-security check %s %s)\n",
            prog, id, dir, dds_strretcode(pp), dir, id);
  return pp;
}
