// exr_io.cpp — OpenEXR output (float RGB + AOV channels) and input (tests).
#include "image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <cstdio>
#include <exception>
#include <unistd.h>

namespace pntr {

bool have_exr() { return true; }

bool write_exr(const std::string &path, int width, int height, const std::vector<float> &rgb,
               const std::vector<Channel> &aovs, std::string *err) {
  std::string tmp = path + ".tmp" + std::to_string(getpid()) + ".exr";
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
    Imf::OutputFile file(tmp.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  } catch (const std::exception &e) {
    std::remove(tmp.c_str());
    *err = path + ": " + e.what();
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    *err = "cannot write " + path;
    return false;
  }
  return true;
}

bool read_exr(const std::string &path, int *width, int *height, std::vector<float> *rgb,
              const std::vector<std::string> &extra, std::vector<std::vector<float>> *extra_out,
              std::string *err) {
  try {
    Imf::InputFile file(path.c_str());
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
      if (!file.header().channels().findChannel(extra[k])) {
        *err = path + ": no channel " + extra[k];
        return false;
      }
      char *b = (char *)(*extra_out)[k].data() -
                (dw.min.x * long(sizeof(float)) + dw.min.y * long(sizeof(float) * size_t(w)));
      fb.insert(extra[k], Imf::Slice(Imf::FLOAT, b, sizeof(float), sizeof(float) * size_t(w)));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    *width = w;
    *height = h;
    return true;
  } catch (const std::exception &e) {
    *err = path + ": " + e.what();
    return false;
  }
}

}  // namespace pntr
