#include "common/h5_file.hpp"

#include <hdf5.h>

#include <filesystem>
#include <stdexcept>

#include "common/errors.hpp"

namespace wovenform::common {

namespace {

/// Closes an HDF5 id when it goes out of scope.
class Id {
 public:
  Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

void silence_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // we report errors ourselves
    return true;
  }();
  (void)done;
}

std::string shape_text(const std::vector<std::size_t>& d) {
  if (d.empty()) return "a scalar";
  std::string s;
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? " x " : "") + std::to_string(d[i]);
  return s;
}

}  // namespace

H5File::H5File(const std::string& path, Mode mode)
    : path_(path), writable_(mode == Mode::truncate) {
  silence_hdf5();
  if (mode == Mode::read) {
    if (!std::filesystem::exists(path))
      throw InputError(path + ": cannot open: no such file, expected an HDF5 file");
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw InputError(path +
                       ": not an HDF5 file (corrupt or another format), expected an HDF5 file");
    file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file_ < 0)
      throw InputError(path + ": HDF5 cannot open the file, expected a readable HDF5 file");
  } else {
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file_ < 0) throw std::runtime_error(path + ": cannot create HDF5 file");
  }
}

H5File::~H5File() {
  if (file_ >= 0) H5Fclose(file_);
}

void H5File::close() {
  if (file_ < 0) return;
  const herr_t r = H5Fclose(file_);
  file_ = -1;
  if (r < 0) throw std::runtime_error(path_ + ": HDF5 close failed (disk full?)");
}

bool H5File::has(const std::string& object) const {
  if (object.empty() || object == "/") return true;
  std::size_t pos = 0;
  while (pos != std::string::npos) {
    pos = object.find('/', pos + 1);
    const std::string prefix = object.substr(0, pos);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

void H5File::create_group(const std::string& group) {
  Id g(H5Gcreate2(file_, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw std::runtime_error(path_ + ": cannot create group " + group);
}

std::int64_t H5File::open_object(const std::string& object) const {
  if (!has(object)) throw InputError(path_, object, "nothing", "a group or dataset there");
  const hid_t o = H5Oopen(file_, object.c_str(), H5P_DEFAULT);
  if (o < 0) throw InputError(path_, object, "an unreadable object", "a group or dataset");
  return o;
}

namespace {
void write_dataset(hid_t file, const std::string& fpath, const std::string& name, const void* data,
                   std::size_t n, const std::vector<std::size_t>& dims, hid_t file_type,
                   hid_t mem_type) {
  std::size_t count = 1;
  for (auto d : dims) count *= d;
  if (count != n)
    throw std::invalid_argument(fpath + ": dataset " + name + ": " + std::to_string(n) +
                                " values for shape " + shape_text(dims));
  std::vector<hsize_t> hd(dims.begin(), dims.end());
  Id space(dims.empty() ? H5Screate(H5S_SCALAR)
                        : H5Screate_simple(static_cast<int>(hd.size()), hd.data(), nullptr),
           H5Sclose);
  Id ds(
      H5Dcreate2(file, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!space.ok() || !ds.ok()) throw std::runtime_error(fpath + ": cannot create dataset " + name);
  if (n > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw std::runtime_error(fpath + ": cannot write dataset " + name);
}
}  // namespace

void H5File::write(const std::string& dataset, const std::vector<double>& data,
                   const std::vector<std::size_t>& dims) {
  write_dataset(file_, path_, dataset, data.data(), data.size(), dims, H5T_IEEE_F64LE,
                H5T_NATIVE_DOUBLE);
}

void H5File::write(const std::string& dataset, const std::vector<int>& data,
                   const std::vector<std::size_t>& dims) {
  write_dataset(file_, path_, dataset, data.data(), data.size(), dims, H5T_STD_I32LE,
                H5T_NATIVE_INT);
}

std::vector<std::size_t> H5File::dims(const std::string& dataset) const {
  if (!has(dataset)) throw InputError(path_, dataset, "no dataset", "a dataset there");
  Id ds(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw InputError(path_, dataset, "a group or unreadable object", "a dataset");
  Id space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw InputError(path_, dataset, "an unreadable dataspace", "a simple dataspace");
  std::vector<hsize_t> hd(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), hd.data(), nullptr);
  return std::vector<std::size_t>(hd.begin(), hd.end());
}

namespace {
template <class T>
std::vector<T> read_numeric(hid_t file, const std::string& fpath, const std::string& name,
                            const std::vector<std::size_t>& shape, hid_t mem_type) {
  Id ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  Id type(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    throw InputError(fpath, name, "a non-numeric dataset", "numbers");
  std::size_t n = 1;
  for (auto d : shape) n *= d;
  std::vector<T> out(n);
  if (n > 0 && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw InputError(fpath, name, "a dataset HDF5 cannot read (corrupt?)", "readable numbers");
  return out;
}
}  // namespace

std::vector<double> H5File::read_doubles(const std::string& dataset,
                                         std::vector<std::size_t>* shape) const {
  const auto d = dims(dataset);
  if (shape) *shape = d;
  return read_numeric<double>(file_, path_, dataset, d, H5T_NATIVE_DOUBLE);
}

std::vector<int> H5File::read_ints(const std::string& dataset,
                                   std::vector<std::size_t>* shape) const {
  const auto d = dims(dataset);
  if (shape) *shape = d;
  return read_numeric<int>(file_, path_, dataset, d, H5T_NATIVE_INT);
}

void H5File::set_attribute(const std::string& object, const std::string& name, double value) {
  Id obj(open_object(object), H5Oclose);
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Id a(H5Acreate2(obj.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
       H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    throw std::runtime_error(path_ + ": cannot write attribute " + object + " " + name);
}

void H5File::set_attribute(const std::string& object, const std::string& name,
                           const std::string& value) {
  Id obj(open_object(object), H5Oclose);
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Id a(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
       H5Aclose);
  if (!a.ok() || H5Awrite(a.get(), type.get(), value.c_str()) < 0)
    throw std::runtime_error(path_ + ": cannot write attribute " + object + " " + name);
}

bool H5File::has_attribute(const std::string& object, const std::string& name) const {
  if (!has(object)) return false;
  Id obj(open_object(object), H5Oclose);
  return H5Aexists(obj.get(), name.c_str()) > 0;
}

double H5File::attribute_double(const std::string& object, const std::string& name) const {
  const std::string where = object + " attribute " + name;
  if (!has_attribute(object, name)) throw InputError(path_, where, "no attribute", "a number");
  Id obj(open_object(object), H5Oclose);
  Id a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  Id type(H5Aget_type(a.get()), H5Tclose);
  Id space(H5Aget_space(a.get()), H5Sclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if ((cls != H5T_FLOAT && cls != H5T_INTEGER) || H5Sget_simple_extent_npoints(space.get()) != 1)
    throw InputError(path_, where, "a non-numeric or non-scalar attribute", "one number");
  double v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    throw InputError(path_, where, "an unreadable attribute", "one number");
  return v;
}

std::string H5File::attribute_string(const std::string& object, const std::string& name) const {
  const std::string where = object + " attribute " + name;
  if (!has_attribute(object, name)) throw InputError(path_, where, "no attribute", "a string");
  Id obj(open_object(object), H5Oclose);
  Id a(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  Id type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw InputError(path_, where, "a non-string attribute", "a string");
  Id space(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)  // the buffers below hold one string
    throw InputError(path_, where, "an array of strings", "one string");
  if (H5Tis_variable_str(type.get()) > 0) {
    Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // no ASCII/UTF-8 conversion exists
    char* s = nullptr;
    if (H5Aread(a.get(), mem.get(), &s) < 0 || !s)
      throw InputError(path_, where, "an unreadable attribute", "a string");
    std::string out(s);
    H5free_memory(s);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::vector<char> buf(size + 1, '\0');
  Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size + 1);
  H5Tset_strpad(mem.get(), H5T_STR_NULLTERM);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
  if (H5Aread(a.get(), mem.get(), buf.data()) < 0)
    throw InputError(path_, where, "an unreadable attribute", "a string");
  return std::string(buf.data());
}

namespace {
herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> H5File::attribute_names(const std::string& object) const {
  Id obj(open_object(object), H5Oclose);
  std::vector<std::string> names;
  hsize_t idx = 0;
  H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names);
  return names;
}

}  // namespace wovenform::common
