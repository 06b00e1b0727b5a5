#include "zeroed_mat.hpp"

#include <cstdlib>
#include <new>

namespace horizon::pipeline::detail {
namespace {

// OpenCV's standard allocator with calloc/free in place of fastMalloc/fastFree
// (which gives 64-byte alignment; calloc's 16 bytes are enough for cv::Mat).
class CallocAllocator final : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, size_t* step,
                         cv::AccessFlag, cv::UMatUsageFlags) const override {
    size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {
      if (step) {
        if (data0 && step[i] != cv::Mat::AUTO_STEP) {
          CV_Assert(total <= step[i]);
          total = step[i];
        } else {
          step[i] = total;
        }
      }
      total *= static_cast<size_t>(sizes[i]);
    }
    auto* data = static_cast<uchar*>(data0 ? data0 : std::calloc(total, 1));
    if (!data)
      throw std::bad_alloc();
    auto* u = new cv::UMatData(this);
    u->data = u->origdata = data;
    u->size = total;
    if (data0)
      u->flags |= cv::UMatData::USER_ALLOCATED;
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override {
    return u != nullptr;
  }

  void deallocate(cv::UMatData* u) const override {
    if (!u)
      return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) {
      std::free(u->origdata);
      u->origdata = nullptr;
    }
    delete u;
  }
};

}  // namespace

cv::Mat zeroed_mat(cv::Size size, int type) {
  // Never destroyed: matrices may outlive static destruction.
  static CallocAllocator* const allocator = new CallocAllocator;
  cv::Mat out;
  out.allocator = allocator;
  out.create(size, type);
  return out;
}

}  // namespace horizon::pipeline::detail
