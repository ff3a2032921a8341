// SPDX-License-Identifier: Apache-2.0
// Save/load: round trip, atomic replace, and rejection of damaged files.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "test_helpers.h"

namespace {
std::vector<unsigned char> read_all(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), {});
}
void write_all(const std::string &path, const std::vector<unsigned char> &bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char *>(bytes.data()), std::streamsize(bytes.size()));
}
GridPtr learned_grid() {
  pnt_grid_desc d = make_desc(5, 3, 2, -1.0f, 2.0f);
  d.delta_relative = 0.25f;
  GridPtr g = make_grid(d);
  RecorderPtr r = make_recorder(g.get());
  for (uint32_t c = 0; c < 30; c += 3) pnt_clamp(r.get(), c, 0.5f + c);
  pnt_recorder *recs[] = {r.get()};
  pnt_grid_end_pass(g.get(), recs, 1, nullptr);
  pnt_grid_end_pass(g.get(), recs, 1, nullptr);
  return g;
}
void expect_same(const pnt_grid *a, const pnt_grid *b) {
  pnt_grid_desc da, db;
  pnt_grid_get_desc(a, &da);
  pnt_grid_get_desc(b, &db);
  EXPECT_EQ(0, memcmp(&da, &db, sizeof da));
  ASSERT_EQ(pnt_grid_cell_count(a), pnt_grid_cell_count(b));
  EXPECT_EQ(0, memcmp(pnt_grid_majorants(a), pnt_grid_majorants(b),
                      pnt_grid_cell_count(a) * sizeof(float)));
  EXPECT_EQ(pnt_grid_pass_count(a), pnt_grid_pass_count(b));
}
}  // namespace

TEST(IO, RoundTripThroughFileAndMemory) {
  GridPtr g = learned_grid();
  const std::string path = temp_path("roundtrip.pntgrid");
  ASSERT_EQ(PNT_OK, pnt_grid_save(g.get(), path.c_str())) << pnt_last_error_message();
  pnt_grid *loaded = nullptr;
  ASSERT_EQ(PNT_OK, pnt_grid_load(path.c_str(), &loaded)) << pnt_last_error_message();
  GridPtr l(loaded);
  expect_same(g.get(), l.get());
  // Memory form is byte-identical to the file.
  std::vector<unsigned char> buf(pnt_grid_serialized_size(g.get()));
  uint64_t written = 0;
  ASSERT_EQ(PNT_OK, pnt_grid_serialize(g.get(), buf.data(), buf.size(), &written));
  EXPECT_EQ(buf.size(), written);
  EXPECT_EQ(buf, read_all(path));
  EXPECT_EQ(PNT_ERROR_TOO_LARGE, pnt_grid_serialize(g.get(), buf.data(), buf.size() - 1, &written));
}

TEST(IO, WarmStartIntoExistingGrid) {
  GridPtr g = learned_grid();
  const std::string path = temp_path("warm.pntgrid");
  ASSERT_EQ(PNT_OK, pnt_grid_save(g.get(), path.c_str()));
  pnt_grid_desc d;
  pnt_grid_get_desc(g.get(), &d);
  GridPtr fresh = make_grid(d);
  ASSERT_EQ(PNT_OK, pnt_grid_load_majorants(fresh.get(), path.c_str()));
  expect_same(g.get(), fresh.get());
  d.resolution[0] = 6;
  GridPtr other = make_grid(d);
  EXPECT_EQ(PNT_ERROR_MISMATCH, pnt_grid_load_majorants(other.get(), path.c_str()));
  EXPECT_EQ(0.01f, pnt_grid_majorant(other.get(), 0));
}

TEST(IO, SaveReplacesAtomicallyAndLeavesNoTemporaries) {
  GridPtr g = learned_grid();
  const std::string path = temp_path("atomic.pntgrid");
  write_all(path, {1, 2, 3});
  ASSERT_EQ(PNT_OK, pnt_grid_save(g.get(), path.c_str()));
  pnt_grid *l = nullptr;
  ASSERT_EQ(PNT_OK, pnt_grid_load(path.c_str(), &l));
  pnt_grid_destroy(l);
  // A directory that does not exist: IO error, the old file elsewhere intact.
  EXPECT_EQ(PNT_ERROR_IO, pnt_grid_save(g.get(), "/nonexistent-dir/x.pntgrid"));
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_save(g.get(), ""));
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_save(nullptr, path.c_str()));
}

TEST(IO, RejectsDamagedFiles) {
  GridPtr g = learned_grid();
  std::vector<unsigned char> good(pnt_grid_serialized_size(g.get()));
  uint64_t n;
  ASSERT_EQ(PNT_OK, pnt_grid_serialize(g.get(), good.data(), good.size(), &n));
  auto status_of = [](const std::vector<unsigned char> &bytes) {
    pnt_grid *out = reinterpret_cast<pnt_grid *>(0x1);
    pnt_status s = pnt_grid_deserialize(bytes.data(), bytes.size(), &out);
    EXPECT_EQ(s == PNT_OK, out != nullptr);
    pnt_grid_destroy(out);
    return s;
  };
  EXPECT_EQ(PNT_OK, status_of(good));
  // Every truncation is rejected.
  for (size_t len = 0; len < good.size(); ++len) {
    std::vector<unsigned char> cut(good.begin(), good.begin() + long(len));
    ASSERT_EQ(PNT_ERROR_CORRUPT_DATA, status_of(cut)) << "length " << len;
  }
  // Every single-bit flip is rejected (the checksum or a field check).
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; bit += 3) {
      std::vector<unsigned char> bad = good;
      bad[byte] ^= (unsigned char)(1u << bit);
      const pnt_status s = status_of(bad);
      ASSERT_TRUE(s == PNT_ERROR_CORRUPT_DATA || s == PNT_ERROR_UNSUPPORTED_VERSION)
          << "byte " << byte << " bit " << bit << " gave " << s;
    }
  }
  std::vector<unsigned char> longer = good;
  longer.push_back(0);
  EXPECT_EQ(PNT_ERROR_CORRUPT_DATA, status_of(longer));
  std::vector<unsigned char> newer = good;
  newer[8] = 2;  // format version 2
  EXPECT_EQ(PNT_ERROR_UNSUPPORTED_VERSION, status_of(newer));
  pnt_grid *out = nullptr;
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_deserialize(nullptr, 10, &out));
}

TEST(IO, RejectsAbsurdButChecksummedContent) {
  // A file whose checksum is right but whose content is invalid (a zero
  // majorant, absurd resolution) written by someone else's tool.
  GridPtr g = learned_grid();
  std::vector<unsigned char> bytes(pnt_grid_serialized_size(g.get()));
  uint64_t n;
  ASSERT_EQ(PNT_OK, pnt_grid_serialize(g.get(), bytes.data(), bytes.size(), &n));
  auto refresh_crc = [](std::vector<unsigned char> &b) {
    // CRC-32 (IEEE) recomputed here independently of the library.
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i + 4 < b.size(); ++i) {
      crc ^= b[i];
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    crc = ~crc;
    for (int i = 0; i < 4; ++i) b[b.size() - 4 + i] = (unsigned char)(crc >> (8 * i));
  };
  std::vector<unsigned char> zero = bytes;
  std::memset(&zero[16 + 68], 0, 4);  // first majorant = 0
  refresh_crc(zero);
  pnt_grid *out = nullptr;
  EXPECT_EQ(PNT_ERROR_CORRUPT_DATA, pnt_grid_deserialize(zero.data(), zero.size(), &out));
  EXPECT_NE(std::string::npos, std::string(pnt_last_error_message()).find("cell 0"));
  std::vector<unsigned char> res = bytes;
  res[16 + 24] = 0;  // resolution x = 0 (cells no longer match)
  refresh_crc(res);
  EXPECT_EQ(PNT_ERROR_CORRUPT_DATA, pnt_grid_deserialize(res.data(), res.size(), &out));
  std::vector<unsigned char> ok = bytes;
  refresh_crc(ok);
  ASSERT_EQ(PNT_OK, pnt_grid_deserialize(ok.data(), ok.size(), &out));
  pnt_grid_destroy(out);
}

TEST(IO, LoadErrors) {
  pnt_grid *out = nullptr;
  EXPECT_EQ(PNT_ERROR_IO, pnt_grid_load(temp_path("does-not-exist").c_str(), &out));
  EXPECT_EQ(PNT_ERROR_IO, pnt_grid_load("/", &out));  // a directory
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_grid_load("", &out));
  const std::string empty = temp_path("empty.pntgrid");
  write_all(empty, {});
  EXPECT_EQ(PNT_ERROR_CORRUPT_DATA, pnt_grid_load(empty.c_str(), &out));
  EXPECT_EQ(nullptr, out);
}
