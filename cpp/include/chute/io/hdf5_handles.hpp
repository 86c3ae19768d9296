/// The HDF5 C library in C++: its error stack as one line of text, handles that close themselves, quiet
/// errors for a scope. Every header of chute that calls HDF5 builds on these.
/// Not thread-safe: the serial HDF5 library must not be used from two threads at once.
#pragma once

#include <hdf5.h>

#include <cctype>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace chute::h5detail {

/// The HDF5 error stack as "outermost (innermost)" on one line, or "" when empty: white space runs
/// (HDF5's messages carry the newline of a timestamp) become one space, and a system error is its text
/// ("No space left on device") rather than HDF5's report of the call.
inline std::string stack_text() {
  std::vector<std::string> msgs;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
        if (e->desc && *e->desc) static_cast<std::vector<std::string>*>(out)->push_back(e->desc);
        return 0;
      },
      &msgs);
  if (msgs.empty()) return "";
  std::string outer = msgs.front(), inner = msgs.back();
  const std::string tag = "error message = '";
  if (const std::size_t at = inner.find(tag); at != std::string::npos)
    inner = inner.substr(at + tag.size(), inner.find('\'', at + tag.size()) - at - tag.size());
  outer = outer.substr(0, outer.find(", errno = "));
  std::string text = msgs.size() == 1 ? inner : outer + " (" + inner + ")", out;
  for (const char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)))
      out += c;
    else if (!out.empty() && out.back() != ' ')
      out += ' ';
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

[[noreturn]] inline void fail(const std::string& what) {
  const std::string detail = stack_text();
  throw std::runtime_error(detail.empty() ? what : what + ": " + detail);
}

inline herr_t check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
  return status;
}

/// Owns one hid_t and closes it with the matching H5?close.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) fail(what);
  }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  /// Close now and report failure (for files: the final flush happens here).
  void close(const std::string& what) { check(close_(std::exchange(id_, -1)), what); }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Turns off HDF5's automatic error printing for the lifetime of the object.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &fn_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, fn_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t fn_ = nullptr;
  void* data_ = nullptr;
};

inline Handle utf8_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create string type");
  check(H5Tset_size(t, H5T_VARIABLE), "cannot create string type");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "cannot create string type");
  return t;
}

}  // namespace chute::h5detail
