/* SPDX-License-Identifier: Apache-2.0 */
/* The MCAP writer (mcap.h): records as the MCAP specification lays them out, little-endian,
 * chunks compressed with libzstd, CRC-32 (the IEEE polynomial, zlib's crc32). */
#include "mcap.h"

#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include <zstd.h>

#define ZSTD_LEVEL 3 /* zstd's default: about 1 s per 100 MB here, a third of the JSON size */

enum op {
  OP_HEADER = 0x01,
  OP_FOOTER = 0x02,
  OP_SCHEMA = 0x03,
  OP_CHANNEL = 0x04,
  OP_MESSAGE = 0x05,
  OP_CHUNK = 0x06,
  OP_MESSAGE_INDEX = 0x07,
  OP_CHUNK_INDEX = 0x08,
  OP_STATISTICS = 0x0B,
  OP_METADATA = 0x0C,
  OP_METADATA_INDEX = 0x0D,
  OP_SUMMARY_OFFSET = 0x0E,
  OP_DATA_END = 0x0F,
};

static const uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/* A growing byte buffer; a failed growth sets failed and later puts do nothing. */
struct buf {
  uint8_t *p;
  size_t len, cap;
  bool failed;
};

static void put(struct buf *b, const void *data, size_t n)
{
  if (b->failed)
    return;
  if (b->len + n > b->cap) {
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + n)
      cap *= 2;
    uint8_t *p = realloc(b->p, cap);
    if (!p) {
      b->failed = true;
      return;
    }
    b->p = p;
    b->cap = cap;
  }
  if (n)
    memcpy(b->p + b->len, data, n);
  b->len += n;
}

static void put_u8(struct buf *b, uint8_t v)
{
  put(b, &v, 1);
}

static void put_le(struct buf *b, uint64_t v, int bytes)
{
  uint8_t x[8];
  for (int i = 0; i < bytes; i++)
    x[i] = (uint8_t)(v >> (8 * i));
  put(b, x, (size_t)bytes);
}

static void put_u16(struct buf *b, uint16_t v)
{
  put_le(b, v, 2);
}
static void put_u32(struct buf *b, uint32_t v)
{
  put_le(b, v, 4);
}
static void put_u64(struct buf *b, uint64_t v)
{
  put_le(b, v, 8);
}

static void put_str(struct buf *b, const char *s)
{
  size_t n = strlen(s);
  put_u32(b, (uint32_t)n);
  put(b, s, n);
}

/* Overwrite a u32 / u64 at off (a length known only after its content). */
static void patch_le(struct buf *b, size_t off, uint64_t v, int bytes)
{
  if (b->failed)
    return;
  for (int i = 0; i < bytes; i++)
    b->p[off + (size_t)i] = (uint8_t)(v >> (8 * i));
}

/* Start a record: opcode and a length patched by end_record. Returns the length's offset. */
static size_t begin_record(struct buf *b, enum op op)
{
  put_u8(b, (uint8_t)op);
  size_t at = b->len;
  put_u64(b, 0);
  return at;
}

static void end_record(struct buf *b, size_t at)
{
  patch_le(b, at, b->len - at - 8, 8);
}

struct schema {
  uint16_t id;
  char *name, *encoding, *data;
  size_t len;
};

struct channel {
  uint16_t id, schema_id;
  char *topic, *encoding;
  uint64_t count;
  struct buf index; /* this chunk's (log_time, offset) pairs */
};

struct chunk_index {
  uint64_t start, end, offset, length, index_length, compressed, uncompressed;
  struct buf index_offsets; /* Map<uint16, uint64> entries */
};

struct meta_index {
  uint64_t offset, length;
  char *name;
};

struct tb_mcap {
  FILE *f;
  char path[512]; /* truncated beyond: for messages only */
  uint64_t pos;   /* bytes written */
  uLong crc;      /* of every byte written since the file's start, or the summary's */
  int error;      /* the first error; later calls do nothing */
  char errmsg[1024];

  struct schema *schemas;
  size_t n_schemas;
  struct channel *channels;
  size_t n_channels;
  struct meta_index *metas;
  size_t n_metas;

  struct buf chunk; /* the open chunk's records, uncompressed */
  uint64_t chunk_start, chunk_end, chunk_messages;
  struct buf zbuf; /* its compressed form */
  struct chunk_index *chunks;
  size_t n_chunks;

  uint64_t messages, first_time, last_time;
};

static int fail(struct tb_mcap *m, int code, const char *what)
{
  if (!m->error) {
    m->error = code;
    snprintf(m->errmsg, sizeof m->errmsg, "%s: %s%s%s", m->path, what,
             code == TB_EIO && errno ? ": " : "", code == TB_EIO && errno ? strerror(errno) : "");
  }
  return m->error;
}

/* Write bytes to the file, counting them into pos and crc. */
static int emit(struct tb_mcap *m, const void *p, size_t n)
{
  if (m->error)
    return m->error;
  if (n == 0)
    return TB_OK; /* crc32 of a NULL buffer would restart the CRC */
  if (fwrite(p, 1, n, m->f) != n)
    return fail(m, TB_EIO, "writing");
  m->crc = crc32(m->crc, p, (uInt)n);
  m->pos += n;
  return TB_OK;
}

static int emit_buf(struct tb_mcap *m, struct buf *b)
{
  if (b->failed)
    return fail(m, TB_ENOMEM, "out of memory");
  int ret = emit(m, b->p, b->len);
  b->len = 0;
  return ret;
}

static char *dup_n(const char *s, size_t n)
{
  char *d = malloc(n + 1);
  if (d) {
    memcpy(d, s, n);
    d[n] = '\0';
  }
  return d;
}

int tb_mcap_open(struct tb_mcap **out, const char *path, const char *library, char *err,
                 size_t err_len)
{
  if (!out || !path || !library)
    return TB_EINVAL;
  struct tb_mcap *m = calloc(1, sizeof *m);
  if (!m)
    return TB_ENOMEM;
  snprintf(m->path, sizeof m->path, "%s", path);
  m->f = fopen(path, "wb");
  if (!m->f) {
    if (err && err_len)
      snprintf(err, err_len, "%s: %s", path, strerror(errno));
    free(m);
    return TB_EIO;
  }
  m->crc = crc32(0L, Z_NULL, 0);
  struct buf b = {0};
  put(&b, magic, sizeof magic);
  size_t at = begin_record(&b, OP_HEADER);
  put_str(&b, ""); /* profile: none of the well-known ones */
  put_str(&b, library);
  end_record(&b, at);
  int ret = emit_buf(m, &b);
  free(b.p);
  if (ret != TB_OK) {
    if (err && err_len)
      snprintf(err, err_len, "%s", m->errmsg);
    tb_mcap_abort(&m);
    return ret;
  }
  *out = m;
  return TB_OK;
}

static void schema_record(struct buf *b, const struct schema *s)
{
  size_t at = begin_record(b, OP_SCHEMA);
  put_u16(b, s->id);
  put_str(b, s->name);
  put_str(b, s->encoding);
  put_u32(b, (uint32_t)s->len);
  put(b, s->data, s->len);
  end_record(b, at);
}

static void channel_record(struct buf *b, const struct channel *c)
{
  size_t at = begin_record(b, OP_CHANNEL);
  put_u16(b, c->id);
  put_u16(b, c->schema_id);
  put_str(b, c->topic);
  put_str(b, c->encoding);
  put_u32(b, 0); /* metadata: an empty map */
  end_record(b, at);
}

int tb_mcap_add_schema(struct tb_mcap *m, const char *name, const char *encoding, const char *data,
                       size_t len, uint16_t *id)
{
  if (!m || !name || !encoding || (!data && len) || !id || m->n_schemas >= UINT16_MAX - 1)
    return TB_EINVAL;
  if (m->error)
    return m->error;
  struct schema *s = realloc(m->schemas, (m->n_schemas + 1) * sizeof *s);
  if (!s)
    return fail(m, TB_ENOMEM, "out of memory");
  m->schemas = s;
  s = &m->schemas[m->n_schemas];
  *s = (struct schema){.id = (uint16_t)(m->n_schemas + 1),
                       .name = strdup(name),
                       .encoding = strdup(encoding),
                       .data = dup_n(data ? data : "", len),
                       .len = len};
  m->n_schemas++;
  if (!s->name || !s->encoding || !s->data)
    return fail(m, TB_ENOMEM, "out of memory");
  /* In the data section at once, before any channel that refers to it. */
  struct buf b = {0};
  schema_record(&b, s);
  int ret = emit_buf(m, &b);
  free(b.p);
  *id = s->id;
  return ret;
}

int tb_mcap_add_channel(struct tb_mcap *m, uint16_t schema_id, const char *topic,
                        const char *message_encoding, uint16_t *id)
{
  if (!m || !topic || !message_encoding || !id || schema_id > m->n_schemas ||
      m->n_channels >= UINT16_MAX - 1)
    return TB_EINVAL;
  if (m->error)
    return m->error;
  struct channel *c = realloc(m->channels, (m->n_channels + 1) * sizeof *c);
  if (!c)
    return fail(m, TB_ENOMEM, "out of memory");
  m->channels = c;
  c = &m->channels[m->n_channels];
  *c = (struct channel){.id = (uint16_t)(m->n_channels + 1),
                        .schema_id = schema_id,
                        .topic = strdup(topic),
                        .encoding = strdup(message_encoding)};
  m->n_channels++;
  if (!c->topic || !c->encoding)
    return fail(m, TB_ENOMEM, "out of memory");
  struct buf b = {0};
  channel_record(&b, c);
  int ret = emit_buf(m, &b);
  free(b.p);
  *id = c->id;
  return ret;
}

/* Compress and write the open chunk, then its message indexes (one per channel that has
 * messages in it, by channel id); remember its chunk index. */
static int flush_chunk(struct tb_mcap *m)
{
  if (m->error || m->chunk_messages == 0)
    return m->error;
  if (m->chunk.failed)
    return fail(m, TB_ENOMEM, "out of memory");
  struct chunk_index *ci = realloc(m->chunks, (m->n_chunks + 1) * sizeof *ci);
  if (!ci)
    return fail(m, TB_ENOMEM, "out of memory");
  m->chunks = ci;
  ci = &m->chunks[m->n_chunks++];
  *ci = (struct chunk_index){
      .start = m->chunk_start, .end = m->chunk_end, .offset = m->pos, .uncompressed = m->chunk.len};

  size_t bound = ZSTD_compressBound(m->chunk.len);
  if (m->zbuf.cap < bound) {
    uint8_t *p = realloc(m->zbuf.p, bound);
    if (!p)
      return fail(m, TB_ENOMEM, "out of memory");
    m->zbuf.p = p;
    m->zbuf.cap = bound;
  }
  size_t z = ZSTD_compress(m->zbuf.p, bound, m->chunk.p, m->chunk.len, ZSTD_LEVEL);
  if (ZSTD_isError(z)) {
    errno = 0;
    return fail(m, TB_EIO, ZSTD_getErrorName(z));
  }
  ci->compressed = z;

  struct buf h = {0};
  put_u8(&h, OP_CHUNK);
  put_u64(&h, 8 + 8 + 8 + 4 + 4 + 4 + 8 + (uint64_t)z);
  put_u64(&h, m->chunk_start);
  put_u64(&h, m->chunk_end);
  put_u64(&h, m->chunk.len);
  put_u32(&h, (uint32_t)crc32(crc32(0L, Z_NULL, 0), m->chunk.p, (uInt)m->chunk.len));
  put_str(&h, "zstd");
  put_u64(&h, z);
  int ret = emit_buf(m, &h);
  if (ret == TB_OK)
    ret = emit(m, m->zbuf.p, z);
  ci->length = m->pos - ci->offset;

  uint64_t index_start = m->pos;
  for (size_t i = 0; i < m->n_channels && ret == TB_OK; i++) {
    struct channel *c = &m->channels[i];
    if (c->index.len == 0)
      continue;
    put_u16(&ci->index_offsets, c->id);
    put_u64(&ci->index_offsets, m->pos);
    size_t at = begin_record(&h, OP_MESSAGE_INDEX);
    put_u16(&h, c->id);
    put_u32(&h, (uint32_t)c->index.len);
    put(&h, c->index.p, c->index.len);
    end_record(&h, at);
    if (c->index.failed)
      h.failed = true;
    ret = emit_buf(m, &h);
    c->index.len = 0;
  }
  free(h.p);
  if (ci->index_offsets.failed)
    return fail(m, TB_ENOMEM, "out of memory");
  ci->index_length = m->pos - index_start;
  m->chunk.len = 0;
  m->chunk_messages = 0;
  return ret;
}

int tb_mcap_add_metadata(struct tb_mcap *m, const char *name, const char *const *keys,
                         const char *const *values, size_t n)
{
  if (!m || !name || (n && (!keys || !values)))
    return TB_EINVAL;
  if (flush_chunk(m) != TB_OK) /* records outside a chunk go between chunks */
    return m->error;
  struct meta_index *mi = realloc(m->metas, (m->n_metas + 1) * sizeof *mi);
  if (!mi)
    return fail(m, TB_ENOMEM, "out of memory");
  m->metas = mi;
  mi = &m->metas[m->n_metas++];
  *mi = (struct meta_index){.offset = m->pos, .name = strdup(name)};
  if (!mi->name)
    return fail(m, TB_ENOMEM, "out of memory");
  struct buf b = {0};
  size_t at = begin_record(&b, OP_METADATA);
  put_str(&b, name);
  size_t map_at = b.len;
  put_u32(&b, 0);
  for (size_t i = 0; i < n; i++) {
    put_str(&b, keys[i]);
    put_str(&b, values[i]);
  }
  patch_le(&b, map_at, b.len - map_at - 4, 4);
  end_record(&b, at);
  int ret = emit_buf(m, &b);
  free(b.p);
  mi->length = m->pos - mi->offset;
  return ret;
}

int tb_mcap_write(struct tb_mcap *m, uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                  uint64_t publish_time_ns, const void *data, size_t len)
{
  if (!m || channel_id == 0 || channel_id > m->n_channels || (!data && len))
    return TB_EINVAL;
  if (m->error)
    return m->error;
  struct channel *c = &m->channels[channel_id - 1];
  put_u64(&c->index, log_time_ns);
  put_u64(&c->index, m->chunk.len);
  size_t at = begin_record(&m->chunk, OP_MESSAGE);
  put_u16(&m->chunk, channel_id);
  put_u32(&m->chunk, sequence);
  put_u64(&m->chunk, log_time_ns);
  put_u64(&m->chunk, publish_time_ns);
  put(&m->chunk, data, len);
  end_record(&m->chunk, at);
  if (m->chunk.failed || c->index.failed)
    return fail(m, TB_ENOMEM, "out of memory");
  if (m->chunk_messages == 0 || log_time_ns < m->chunk_start)
    m->chunk_start = log_time_ns;
  if (m->chunk_messages == 0 || log_time_ns > m->chunk_end)
    m->chunk_end = log_time_ns;
  if (m->messages == 0 || log_time_ns < m->first_time)
    m->first_time = log_time_ns;
  if (m->messages == 0 || log_time_ns > m->last_time)
    m->last_time = log_time_ns;
  m->chunk_messages++;
  m->messages++;
  c->count++;
  return m->chunk.len >= TB_MCAP_CHUNK_BYTES ? flush_chunk(m) : TB_OK;
}

uint64_t tb_mcap_channel_count(const struct tb_mcap *m, uint16_t channel_id)
{
  return m && channel_id >= 1 && channel_id <= m->n_channels ? m->channels[channel_id - 1].count
                                                             : 0;
}

/* One group of summary records: its opcode, start and length, for a Summary Offset. */
struct group {
  uint8_t op;
  uint64_t start, length;
};

static int write_summary(struct tb_mcap *m, struct group *groups, size_t *n_groups)
{
  struct buf b = {0};
  int ret = TB_OK;
  *n_groups = 0;
#define GROUP(opcode, body)                                                                        \
  do {                                                                                             \
    uint64_t start = m->pos;                                                                       \
    body;                                                                                          \
    if ((ret = emit_buf(m, &b)) != TB_OK)                                                          \
      goto out;                                                                                    \
    if (m->pos > start)                                                                            \
      groups[(*n_groups)++] = (struct group){(opcode), start, m->pos - start};                     \
  } while (0)
  GROUP(OP_SCHEMA, for (size_t i = 0; i < m->n_schemas; i++) schema_record(&b, &m->schemas[i]));
  GROUP(OP_CHANNEL, for (size_t i = 0; i < m->n_channels; i++) channel_record(&b, &m->channels[i]));
  GROUP(OP_STATISTICS, {
    size_t at = begin_record(&b, OP_STATISTICS);
    put_u64(&b, m->messages);
    put_u16(&b, (uint16_t)m->n_schemas);
    put_u32(&b, (uint32_t)m->n_channels);
    put_u32(&b, 0); /* attachments */
    put_u32(&b, (uint32_t)m->n_metas);
    put_u32(&b, (uint32_t)m->n_chunks);
    put_u64(&b, m->messages ? m->first_time : 0);
    put_u64(&b, m->messages ? m->last_time : 0);
    put_u32(&b, (uint32_t)(m->n_channels * 10));
    for (size_t i = 0; i < m->n_channels; i++) {
      put_u16(&b, m->channels[i].id);
      put_u64(&b, m->channels[i].count);
    }
    end_record(&b, at);
  });
  GROUP(
      OP_CHUNK_INDEX, for (size_t i = 0; i < m->n_chunks; i++) {
        const struct chunk_index *ci = &m->chunks[i];
        size_t at = begin_record(&b, OP_CHUNK_INDEX);
        put_u64(&b, ci->start);
        put_u64(&b, ci->end);
        put_u64(&b, ci->offset);
        put_u64(&b, ci->length);
        put_u32(&b, (uint32_t)ci->index_offsets.len);
        put(&b, ci->index_offsets.p, ci->index_offsets.len);
        put_u64(&b, ci->index_length);
        put_str(&b, "zstd");
        put_u64(&b, ci->compressed);
        put_u64(&b, ci->uncompressed);
        end_record(&b, at);
      });
  GROUP(
      OP_METADATA_INDEX, for (size_t i = 0; i < m->n_metas; i++) {
        size_t at = begin_record(&b, OP_METADATA_INDEX);
        put_u64(&b, m->metas[i].offset);
        put_u64(&b, m->metas[i].length);
        put_str(&b, m->metas[i].name);
        end_record(&b, at);
      });
#undef GROUP
out:
  free(b.p);
  return ret;
}

static void free_all(struct tb_mcap *m)
{
  for (size_t i = 0; i < m->n_schemas; i++) {
    free(m->schemas[i].name);
    free(m->schemas[i].encoding);
    free(m->schemas[i].data);
  }
  for (size_t i = 0; i < m->n_channels; i++) {
    free(m->channels[i].topic);
    free(m->channels[i].encoding);
    free(m->channels[i].index.p);
  }
  for (size_t i = 0; i < m->n_chunks; i++)
    free(m->chunks[i].index_offsets.p);
  for (size_t i = 0; i < m->n_metas; i++)
    free(m->metas[i].name);
  free(m->schemas);
  free(m->channels);
  free(m->chunks);
  free(m->metas);
  free(m->chunk.p);
  free(m->zbuf.p);
  free(m);
}

int tb_mcap_close(struct tb_mcap **mp, char *err, size_t err_len)
{
  if (!mp || !*mp)
    return TB_OK;
  struct tb_mcap *m = *mp;
  *mp = NULL;
  int ret = flush_chunk(m);
  struct buf b = {0};
  if (ret == TB_OK) {
    /* Data End: the CRC of every byte before it. */
    uint32_t data_crc = (uint32_t)m->crc;
    size_t at = begin_record(&b, OP_DATA_END);
    put_u32(&b, data_crc);
    end_record(&b, at);
    ret = emit_buf(m, &b);
  }
  struct group groups[8];
  size_t n_groups = 0;
  uint64_t summary_start = m->pos, offsets_start = 0;
  if (ret == TB_OK) {
    m->crc = crc32(0L, Z_NULL, 0); /* the summary CRC starts here */
    ret = write_summary(m, groups, &n_groups);
  }
  if (ret == TB_OK) {
    offsets_start = m->pos;
    for (size_t i = 0; i < n_groups; i++) {
      size_t at = begin_record(&b, OP_SUMMARY_OFFSET);
      put_u8(&b, groups[i].op);
      put_u64(&b, groups[i].start);
      put_u64(&b, groups[i].length);
      end_record(&b, at);
    }
    ret = emit_buf(m, &b);
  }
  if (ret == TB_OK) {
    put_u8(&b, OP_FOOTER);
    put_u64(&b, 8 + 8 + 4);
    put_u64(&b, summary_start);
    put_u64(&b, offsets_start);
    ret = emit_buf(m, &b); /* the summary CRC ends after summary_offset_start */
    put_u32(&b, (uint32_t)m->crc);
    put(&b, magic, sizeof magic);
    if (ret == TB_OK)
      ret = emit_buf(m, &b);
  }
  free(b.p);
  if (fclose(m->f) != 0 && ret == TB_OK)
    ret = fail(m, TB_EIO, "closing");
  if (ret != TB_OK && err && err_len)
    snprintf(err, err_len, "%s", m->errmsg[0] ? m->errmsg : tb_strerror(ret));
  free_all(m);
  return ret;
}

void tb_mcap_abort(struct tb_mcap **mp)
{
  if (!mp || !*mp)
    return;
  fclose((*mp)->f);
  free_all(*mp);
  *mp = NULL;
}
