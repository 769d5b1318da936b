#pragma once
// Scratch memory of an algorithm object whose compute() is const: the buffers one call needs,
// kept for the next, so a stream of frames of one size allocates (and page-faults) once instead of
// on every frame (at 640x480, fresh buffers cost more than some of the steps using them).
#include <memory>

namespace kinect3d {

/// Holds a T created on first use. Copying the owner gives the copy no buffers (cv::Mat copies
/// would share pixels, and two objects would write into each other's); one object must not
/// compute on two threads at once. T may be incomplete where the owner is declared: it is only
/// created and destroyed where get() is called.
template <class T>
class Scratch {
 public:
  Scratch() = default;
  Scratch(const Scratch&) {}
  Scratch& operator=(const Scratch&) {
    ptr_.reset();
    return *this;
  }
  Scratch(Scratch&&) noexcept = default;
  Scratch& operator=(Scratch&&) noexcept = default;

  T& get() const {
    if (!ptr_) ptr_ = Ptr(new T, [](T* t) { delete t; });
    return *ptr_;
  }

 private:
  using Ptr = std::unique_ptr<T, void (*)(T*)>;
  mutable Ptr ptr_{nullptr, nullptr};
};

}  // namespace kinect3d
