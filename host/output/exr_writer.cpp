// OpenEXR renders: the linear, exposed radiance of a render as R, G, B scanlines (ZIP), in half
// floats (or 32-bit floats). OpenEXR seeks back to write its line offsets, so the file is encoded
// in memory and then written to the stream in one piece (which may be a pipe).
#include <tpde/output.h>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace tpde {
namespace {

// An Imf::OStream over a growing string.
class MemoryStream : public Imf::OStream {
 public:
  MemoryStream() : Imf::OStream("(memory)") {}
  void write(const char c[], int n) override {
    if (pos_ + size_t(n) > data_.size()) data_.resize(pos_ + size_t(n));
    std::memcpy(data_.data() + pos_, c, size_t(n));
    pos_ += size_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = size_t(pos); }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
  size_t pos_ = 0;
};

}  // namespace

void write_exr(std::ostream& out, const Image& img, bool full_float) {
  if (img.linear.size() != size_t(img.width) * size_t(img.height) * 3 || img.width < 1)
    throw std::runtime_error("EXR output needs a linear render (RenderOptions::linear)");
  MemoryStream mem;
  try {
    Imf::Header header(img.width, img.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType type = full_float ? Imf::FLOAT : Imf::HALF;
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(type));
    Imf::FrameBuffer fb;
    // OpenEXR writes the frame buffer's type: halves are converted here (values beyond 65504
    // become infinite, which --exr-float avoids).
    std::vector<half> halves(full_float ? 0 : img.linear.size());
    for (size_t i = 0; i < halves.size(); ++i) halves[i] = half(img.linear[i]);
    char* base = full_float ? reinterpret_cast<char*>(const_cast<float*>(img.linear.data()))
                            : reinterpret_cast<char*>(halves.data());
    const size_t size = full_float ? sizeof(float) : sizeof(half);
    const size_t xs = 3 * size, ys = xs * size_t(img.width);
    for (int c = 0; c < 3; ++c) fb.insert(std::string(1, "RGB"[c]), Imf::Slice(type, base + c * size, xs, ys));
    Imf::OutputFile file(mem, header);
    file.setFrameBuffer(fb);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("EXR encoding failed: ") + e.what());
  }
  out.write(mem.data().data(), std::streamsize(mem.data().size()));
}

}  // namespace tpde
