#pragma once
/// A small HDF5 file handle (C API behind it; hdf5.h is not included here, so users of common do
/// not need HDF5's include path). Datasets are row-major doubles or ints; attributes are doubles
/// or strings attached to a group or dataset ("/" is the root group).
///
/// Read errors throw InputError "FILE: at /object: got ..., expected ..."; write errors throw
/// std::runtime_error naming the file and the object.
#include <cstdint>
#include <string>
#include <vector>

namespace wovenform::common {

class H5File {
 public:
  enum class Mode {
    read,      ///< existing file, read only
    truncate,  ///< new file (an existing one is replaced)
  };
  H5File(const std::string& path, Mode mode);
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();
  /// Closes the file now (flushes everything); later calls throw. Idempotent.
  void close();

  const std::string& path() const { return path_; }
  /// True if the group or dataset exists (every link along the path is checked).
  bool has(const std::string& object) const;
  /// Creates a group (its parent must exist).
  void create_group(const std::string& group);

  /// Dataset of shape `dims` (product = data.size()), row-major.
  void write(const std::string& dataset, const std::vector<double>& data,
             const std::vector<std::size_t>& dims);
  void write(const std::string& dataset, const std::vector<int>& data,
             const std::vector<std::size_t>& dims);
  /// Reads a numeric dataset (converted to double / int); its shape goes to *dims if given.
  std::vector<double> read_doubles(const std::string& dataset,
                                   std::vector<std::size_t>* dims = nullptr) const;
  std::vector<int> read_ints(const std::string& dataset,
                             std::vector<std::size_t>* dims = nullptr) const;
  /// Shape of a dataset.
  std::vector<std::size_t> dims(const std::string& dataset) const;

  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  bool has_attribute(const std::string& object, const std::string& name) const;
  double attribute_double(const std::string& object, const std::string& name) const;
  /// Fixed- or variable-length string attribute.
  std::string attribute_string(const std::string& object, const std::string& name) const;
  std::vector<std::string> attribute_names(const std::string& object) const;

 private:
  std::int64_t open_object(const std::string& object) const;  ///< hid_t; InputError if absent
  std::string path_;
  std::int64_t file_ = -1;  ///< hid_t
  bool writable_ = false;
};

}  // namespace wovenform::common
