// SPDX-License-Identifier: Apache-2.0
// exr_io.cpp — OpenEXR output (float RGB + AOV channels) and input (tests).
#include "image_io.h"
#include "pnt_fail.h"
#include "text_file.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <ImfIO.h>

#include <cstdint>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace pntr {

bool have_exr() { return true; }

namespace {
// OpenEXR writes into memory; the bytes then go through the one atomic
// writer (write_file_atomic), like every file pnt-render writes.
class MemoryStream : public Imf::OStream {
 public:
  MemoryStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (pos_ + uint64_t(n) > data_.size()) data_.resize(size_t(pos_) + size_t(n));
    std::memcpy(&data_[size_t(pos_)], c, size_t(n));
    pos_ += uint64_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  const std::string &data() const { return data_; }

 private:
  std::string data_;
  uint64_t pos_ = 0;
};
// ...and reads from memory: the file is read first by read_regular_file, so
// a FIFO, device or directory named as an input is an error, never a hang.
class MemoryIStream : public Imf::IStream {
 public:
  explicit MemoryIStream(const std::string &d) : Imf::IStream("memory"), data_(d) {}
  bool read(char c[], int n) override {
    if (n < 0 || uint64_t(n) > data_.size() - pos_) throw std::runtime_error("unexpected end of file");
    std::memcpy(c, data_.data() + pos_, size_t(n));
    pos_ += uint64_t(n);
    return pos_ < data_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override {
    if (pos > data_.size()) throw std::runtime_error("seek past the end of file");
    pos_ = pos;
  }

 private:
  const std::string &data_;
  uint64_t pos_ = 0;
};

// The largest EXR read (a 16384^2 RGB float image with a few AOVs).
constexpr uint64_t kMaxExrBytes = uint64_t(8) << 30;
}  // namespace

pnt_status write_exr(const std::string &path, int width, int height, const std::vector<float> &rgb,
                     const std::vector<Channel> &aovs) {
  MemoryStream stream;
  try {
    Imf::Header header(width, height);
    Imf::FrameBuffer fb;
    const size_t px = sizeof(float) * 3, row = px * size_t(width);
    const char names[3] = {'R', 'G', 'B'};
    for (int c = 0; c < 3; ++c) {
      header.channels().insert(std::string(1, names[c]), Imf::Channel(Imf::FLOAT));
      fb.insert(std::string(1, names[c]),
                Imf::Slice(Imf::FLOAT, (char *)(rgb.data() + c), px, row));
    }
    for (const Channel &ch : aovs) {
      header.channels().insert(ch.name, Imf::Channel(Imf::FLOAT));
      fb.insert(ch.name, Imf::Slice(Imf::FLOAT, (char *)ch.data->data(), sizeof(float),
                                    sizeof(float) * size_t(width)));
    }
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  } catch (const std::exception &e) {
    return pnt_fail(PNT_ERROR_IO, "%s: %s", path.c_str(), e.what());
  }
  return write_file_atomic(path, stream.data());
}

pnt_status read_exr(const std::string &path, int *width, int *height, std::vector<float> *rgb,
                    const std::vector<std::string> &extra,
                    std::vector<std::vector<float>> *extra_out) {
  std::string bytes;
  const pnt_status st = read_regular_file(path, kMaxExrBytes, &bytes);
  if (st != PNT_OK) return st;
  try {
    MemoryIStream stream(bytes);
    Imf::InputFile file(stream);
    Imath::Box2i dw = file.header().dataWindow();
    int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    rgb->assign(size_t(w) * size_t(h) * 3, 0.0f);
    extra_out->assign(extra.size(), std::vector<float>(size_t(w) * size_t(h), 0.0f));
    Imf::FrameBuffer fb;
    const size_t px = sizeof(float) * 3, row = px * size_t(w);
    char *base = (char *)rgb->data() - (dw.min.x * long(px) + dw.min.y * long(row));
    const char *names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + sizeof(float) * size_t(c), px, row));
    for (size_t k = 0; k < extra.size(); ++k) {
      if (!file.header().channels().findChannel(extra[k]))
        return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: no channel %s", path.c_str(), extra[k].c_str());
      char *b = (char *)(*extra_out)[k].data() -
                (dw.min.x * long(sizeof(float)) + dw.min.y * long(sizeof(float) * size_t(w)));
      fb.insert(extra[k], Imf::Slice(Imf::FLOAT, b, sizeof(float), sizeof(float) * size_t(w)));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    *width = w;
    *height = h;
    return PNT_OK;
  } catch (const std::exception &e) {
    return pnt_fail(PNT_ERROR_CORRUPT_DATA, "%s: %s", path.c_str(), e.what());
  }
}

}  // namespace pntr
