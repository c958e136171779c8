// Binary tables through the formats' own libraries: HDF5 (the HDF Group's C library; also
// MATLAB v7.3 files, which are HDF5 behind a 512-byte header), MATLAB v5 (matio), NumPy
// .npz archives (libzip). The .npy header is a short Python literal, read here per the
// format's specification (numpy.lib.format, "Format version 1.0" to "3.0"). Every shape is
// checked against the size limit before any allocation.
//
// This file is the readers' module (otf-readers.so), which a tool loads only when it reads
// a binary file: HDF5 alone brings some 35 libraries (curl, ssl, kerberos) that a tool
// reading text has no use for at start-up.
#include <hdf5.h>
#include <matio.h>
#include <zip.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>

#include "cli/cli.hpp"
#include "cli/table.hpp"

namespace otf::cli {

namespace {

constexpr char hdf5_signature[] = "\x89HDF\r\n\x1a\n";

std::string first_bytes(const std::string& path, std::size_t offset, std::size_t n) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(offset));
    std::string bytes(n, '\0');
    in.read(&bytes[0], static_cast<std::streamsize>(n));
    bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
    return bytes;
}

bool is_hdf5(const std::string& path) {
    // The superblock sits at 0, 512, 1024, 2048, ... (HDF5 file format spec, section II.A).
    for (std::size_t offset : {0, 512, 1024, 2048})
        if (first_bytes(path, offset, 8) == std::string(hdf5_signature, 8)) return true;
    return false;
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out.empty() ? "nothing" : out;
}

// The name to read: the one given, or the file's only one; `kind` is "datasets", ...
std::string chosen_name(const std::string& given, const std::vector<std::string>& names, const std::string& path,
                        const char* kind, const char* placeholder) {
    if (!given.empty()) return given;
    if (names.size() != 1)
        throw InputError(path + " holds " + std::to_string(names.size()) + " " + kind + "; name one as " + path +
                         ":" + placeholder + " (it has: " + joined(names) + ")");
    return names[0];
}

// Numeric columns (column-major in `data`: rows x cols) into a Table through the request.
Table to_table(const std::string& label, const std::vector<std::string>& names,
               std::vector<std::vector<double>> columns, const TableRequest& request) {
    const std::size_t rows = columns.empty() ? 0 : columns[0].size();
    const std::vector<int> index = resolve_columns(names, columns.size(), request, label);
    std::map<std::string, std::vector<double>> values;
    for (std::size_t c = 0; c < request.columns.size(); ++c) {
        if (index[c] < 0) continue;
        std::vector<double>& column = columns[static_cast<std::size_t>(index[c])];
        for (std::size_t r = 0; r < column.size(); ++r)
            if (!std::isfinite(column[r]) && !request.columns[c].empty_is_nan)
                throw InputError(label + ", row " + std::to_string(r + 1) + " (" + request.columns[c].name +
                                 "): " + std::to_string(column[r]) + " is not a finite number");
        values[request.columns[c].name] = std::move(column);
    }
    if (rows == 0) throw InputError(label + ": the array is empty");
    return Table(label, std::move(values), rows, {});
}

// A rows x cols shape into columns, refusing what passes the limit before allocating.
std::vector<std::vector<double>> shaped(const std::string& label, std::size_t rows, std::size_t cols,
                                        const TableRequest& request) {
    if (cols > 0 && rows > std::numeric_limits<std::uint64_t>::max() / 8 / cols)
        check_size(label, std::numeric_limits<std::uint64_t>::max(), request);
    check_size(label, static_cast<std::uint64_t>(rows) * cols * 8, request);
    if (cols > 4096) throw InputError(label + ": " + std::to_string(cols) + " columns; a table has at most 4096");
    return std::vector<std::vector<double>>(cols, std::vector<double>(rows));
}

// ---- HDF5 ------------------------------------------------------------------------------

struct Hid {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Hid() {
        if (id >= 0) close(id);
    }
};

herr_t collect_dataset(hid_t, const char* name, const H5O_info_t* info, void* data) {
    if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
    return 0;
}

std::vector<std::string> hdf5_datasets(hid_t file) {
    std::vector<std::string> names;
    H5Ovisit(file, H5_INDEX_NAME, H5_ITER_NATIVE, collect_dataset, &names);
    return names;
}

// MATLAB v7.3 stores an r x c matrix as a c x r dataset (column-major): `transposed`.
Table read_hdf5(const std::string& path, std::string name, const TableRequest& request, bool transposed) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are ours to report
    const Hid file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw InputError(path + ": not a readable HDF5 file (corrupt or truncated)");
    const std::vector<std::string> all = hdf5_datasets(file.id);
    name = chosen_name(name, all, path, "datasets", "/NAME");
    if (name[0] != '/') name = "/" + name;
    const std::string label = path + ":" + name;
    if (H5Lexists(file.id, name.c_str(), H5P_DEFAULT) <= 0)
        throw InputError(path + " has no dataset '" + name + "' (it has: " + joined(all) + ")");
    const Hid set{H5Dopen2(file.id, name.c_str(), H5P_DEFAULT), H5Dclose};
    if (set.id < 0) throw InputError(label + ": not a dataset (a group?); its datasets are: " + joined(all));
    const Hid type{H5Dget_type(set.id), H5Tclose};
    const Hid space{H5Dget_space(set.id), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(space.id);
    hsize_t dims[2] = {0, 0};
    if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0)
        throw InputError(label + ": a dataset of rank " + std::to_string(rank) + "; a table is 1-D or 2-D");
    const H5T_class_t kind = H5Tget_class(type.id);
    if (kind == H5T_COMPOUND) {  // a table with named fields, one column each
        if (rank != 1) throw InputError(label + ": a compound dataset must be 1-D");
        const int members = H5Tget_nmembers(type.id);
        std::vector<std::string> names;
        auto columns = shaped(label, dims[0], static_cast<std::size_t>(std::max(members, 0)), request);
        for (int m = 0; m < members; ++m) {
            char* member = H5Tget_member_name(type.id, static_cast<unsigned>(m));
            names.emplace_back(member);
            H5free_memory(member);
            const H5T_class_t member_kind = H5Tget_member_class(type.id, static_cast<unsigned>(m));
            if (member_kind != H5T_FLOAT && member_kind != H5T_INTEGER) continue;  // left absent
            const Hid one{H5Tcreate(H5T_COMPOUND, sizeof(double)), H5Tclose};
            H5Tinsert(one.id, names.back().c_str(), 0, H5T_NATIVE_DOUBLE);
            if (H5Dread(set.id, one.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, columns[m].data()) < 0)
                throw InputError(label + ": cannot read field '" + names.back() + "'");
        }
        return to_table(label, names, std::move(columns), request);
    }
    if (kind != H5T_FLOAT && kind != H5T_INTEGER)
        throw InputError(label + ": holds neither numbers nor a table of numbers");
    const std::size_t outer = dims[0], inner = rank == 2 ? dims[1] : 1;
    const std::size_t rows = transposed && rank == 2 ? inner : outer;
    const std::size_t cols = transposed && rank == 2 ? outer : inner;
    // A MATLAB row vector (1 x n) is a column of n here too.
    const bool vector = rank == 2 && (transposed ? outer == 1 : inner == 1);
    check_size(label, static_cast<std::uint64_t>(outer) * inner * 8, request);
    std::vector<double> flat(outer * inner);
    if (H5Dread(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()) < 0)
        throw InputError(label + ": cannot read the dataset (corrupt?)");
    if (vector || rank == 1) return to_table(label, {}, {std::move(flat)}, request);
    auto columns = shaped(label, rows, cols, request);
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c)
            columns[c][r] = transposed ? flat[c * rows + r] : flat[r * cols + c];
    return to_table(label, {}, std::move(columns), request);
}

// ---- NumPy .npy (in memory) -------------------------------------------------------------

std::string dict_value(const std::string& header, const std::string& key) {
    const std::size_t at = header.find("'" + key + "'");
    if (at == std::string::npos) return "";
    std::size_t start = header.find(':', at);
    if (start == std::string::npos) return "";
    ++start;
    while (start < header.size() && header[start] == ' ') ++start;
    if (start < header.size() && header[start] == '(') return header.substr(start, header.find(')', start) - start + 1);
    if (start < header.size() && header[start] == '[') return "[";  // a structured dtype
    const std::size_t end = header.find_first_of(",}", start);
    return header.substr(start, end - start);
}

Table read_npy(const std::string& label, const std::string& bytes, const TableRequest& request) {
    if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
        throw InputError(label + ": not a NumPy .npy array (no \\x93NUMPY magic)");
    const int major = static_cast<unsigned char>(bytes[6]);
    std::size_t header_length = 0, header_start = 0;
    if (major == 1) {
        header_length = static_cast<unsigned char>(bytes[8]) | static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8;
        header_start = 10;
    } else if (major == 2 || major == 3) {
        if (bytes.size() < 12) throw InputError(label + ": a truncated .npy header");
        for (int i = 0; i < 4; ++i)
            header_length |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
        header_start = 12;
    } else {
        throw InputError(label + ": .npy format version " + std::to_string(major) + " is not known");
    }
    if (header_start + header_length > bytes.size()) throw InputError(label + ": a truncated .npy header");
    const std::string header = bytes.substr(header_start, header_length);
    std::string descr = dict_value(header, "descr");
    if (descr == "[")
        throw InputError(label + ": a structured array; save each column as its own array (in an .npz)");
    descr.erase(std::remove(descr.begin(), descr.end(), '\''), descr.end());
    if (descr.size() < 3) throw InputError(label + ": an .npy header without a dtype");
    const char order = descr[0], kind = descr[1];
    const std::size_t size = static_cast<std::size_t>(std::atoi(descr.c_str() + 2));
    const bool big_endian = order == '>';
    const bool known = (kind == 'f' && (size == 4 || size == 8)) ||
                       ((kind == 'i' || kind == 'u') && (size == 1 || size == 2 || size == 4 || size == 8));
    if (!known || (order != '<' && order != '>' && order != '|' && order != '='))
        throw InputError(label + ": dtype '" + descr + "'; a table is of floats or integers");
    const bool fortran = dict_value(header, "fortran_order").find("True") != std::string::npos;
    const std::string shape_text = dict_value(header, "shape");
    std::vector<std::size_t> shape;
    for (std::size_t i = 0; i < shape_text.size();) {
        if (std::isdigit(static_cast<unsigned char>(shape_text[i]))) {
            std::size_t end = i;
            while (end < shape_text.size() && std::isdigit(static_cast<unsigned char>(shape_text[end]))) ++end;
            if (end - i > 15) throw InputError(label + ": an .npy shape too large to hold");
            shape.push_back(std::stoull(shape_text.substr(i, end - i)));
            i = end;
        } else {
            ++i;
        }
    }
    if (shape.empty() || shape.size() > 2)
        throw InputError(label + ": an array of " + std::to_string(shape.size()) + " dimensions; a table is 1-D or 2-D");
    const std::size_t rows = shape[0], cols = shape.size() == 2 ? shape[1] : 1;
    auto columns = shaped(label, rows, cols, request);
    const std::size_t data_start = header_start + header_length;
    if (bytes.size() - data_start < rows * cols * size)
        throw InputError(label + ": the data are shorter than the shape (" + std::to_string(rows) + " x " +
                         std::to_string(cols) + ") says: truncated");
    const unsigned char* data = reinterpret_cast<const unsigned char*>(bytes.data() + data_start);
    // Little-endian doubles with each column contiguous (one column, or Fortran order) on a
    // little-endian machine: the columns are the bytes as they stand.
    const std::uint16_t probe = 1;
    unsigned char host_first_byte;
    std::memcpy(&host_first_byte, &probe, 1);
    if (kind == 'f' && size == 8 && !big_endian && host_first_byte == 1 && (cols == 1 || fortran)) {
        for (std::size_t c = 0; c < cols; ++c) std::memcpy(columns[c].data(), data + c * rows * 8, rows * 8);
        return to_table(label, {}, std::move(columns), request);
    }
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c) {
            const std::size_t i = fortran ? c * rows + r : r * cols + c;
            unsigned char raw[8];
            for (std::size_t b = 0; b < size; ++b) raw[b] = data[i * size + (big_endian ? size - 1 - b : b)];
            double v = 0;
            if (kind == 'f' && size == 8) { double d; std::memcpy(&d, raw, 8); v = d; }
            else if (kind == 'f') { float f; std::memcpy(&f, raw, 4); v = f; }
            else {
                std::uint64_t u = 0;
                for (std::size_t b = 0; b < size; ++b) u |= static_cast<std::uint64_t>(raw[b]) << (8 * b);
                if (kind == 'i' && size < 8 && (u >> (8 * size - 1)) != 0) u |= ~std::uint64_t{0} << (8 * size);
                v = kind == 'i' ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
            }
            columns[c][r] = v;
        }
    return to_table(label, {}, std::move(columns), request);
}

std::string read_file(const std::string& path, const TableRequest& request) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw InputError(path + ": cannot open the file for reading");
    const std::streamoff size = in.tellg();
    check_size(path, static_cast<std::uint64_t>(std::max<std::streamoff>(size, 0)), request);
    std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(size, 0)), '\0');
    in.seekg(0);
    in.read(&bytes[0], size);
    return bytes;
}

// ---- NumPy .npz (libzip) ---------------------------------------------------------------

Table read_npz(const std::string& path, const std::string& name, const TableRequest& request) {
    int error = 0;
    const std::unique_ptr<zip_t, int (*)(zip_t*)> archive(zip_open(path.c_str(), ZIP_RDONLY, &error), zip_close);
    if (!archive) throw InputError(path + ": not a readable .npz (zip) archive");
    std::vector<std::string> arrays;
    const zip_int64_t entries = zip_get_num_entries(archive.get(), 0);
    for (zip_int64_t i = 0; i < entries; ++i) {
        std::string entry = zip_get_name(archive.get(), static_cast<zip_uint64_t>(i), 0);
        if (entry.size() > 4 && entry.compare(entry.size() - 4, 4, ".npy") == 0) entry.resize(entry.size() - 4);
        arrays.push_back(entry);
    }
    const std::string chosen = chosen_name(name, arrays, path, "arrays", "NAME");
    const std::string entry = chosen + ".npy";
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat(archive.get(), entry.c_str(), 0, &st) != 0)
        throw InputError(path + " has no array '" + chosen + "' (it has: " + joined(arrays) + ")");
    const std::string label = path + ":" + chosen;
    check_size(label, st.size, request);
    const std::unique_ptr<zip_file_t, int (*)(zip_file_t*)> file(zip_fopen(archive.get(), entry.c_str(), 0), zip_fclose);
    if (!file) throw InputError(label + ": cannot read the array from the archive");
    std::string bytes(static_cast<std::size_t>(st.size), '\0');
    if (zip_fread(file.get(), &bytes[0], st.size) != static_cast<zip_int64_t>(st.size))
        throw InputError(label + ": the archive entry is corrupt or truncated");
    return read_npy(label, bytes, request);
}

// ---- MATLAB v5 (matio) -----------------------------------------------------------------

void quiet_matio(int, char*) {}  // matio's messages would repeat ours on stderr

Table read_mat5(const std::string& path, const std::string& name, const TableRequest& request) {
    Mat_LogInitFunc("otforce", quiet_matio);
    const std::unique_ptr<mat_t, int (*)(mat_t*)> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY), Mat_Close);
    if (!mat) throw InputError(path + ": not a MATLAB .mat file that can be read (corrupt, or not v4/v5/v7.3)");
    std::vector<std::string> names;
    while (matvar_t* info = Mat_VarReadNextInfo(mat.get())) {
        if (info->name != nullptr) names.emplace_back(info->name);
        Mat_VarFree(info);
    }
    const std::string chosen = chosen_name(name, names, path, "variables", "NAME");
    const std::string label = path + ":" + chosen;
    if (std::find(names.begin(), names.end(), chosen) == names.end())
        throw InputError(path + " has no variable '" + chosen + "' (it has: " + joined(names) + ")");
    Mat_Rewind(mat.get());
    const std::unique_ptr<matvar_t, void (*)(matvar_t*)> info(Mat_VarReadInfo(mat.get(), chosen.c_str()), Mat_VarFree);
    if (!info) throw InputError(label + ": cannot read the variable (corrupt?)");
    if (info->class_type == MAT_C_STRUCT || info->class_type == MAT_C_CELL || info->class_type == MAT_C_OBJECT)
        throw InputError(label + ": a " + std::string(info->class_type == MAT_C_STRUCT ? "struct" : info->class_type == MAT_C_CELL ? "cell array" : "object") +
                         "; save the numbers as a plain numeric variable (e.g. x = s.field) and name that");
    if (info->isComplex || info->class_type < MAT_C_DOUBLE || info->class_type > MAT_C_UINT64 || info->rank != 2)
        throw InputError(label + ": not a real numeric vector or matrix");
    const std::size_t rows = info->dims[0], cols = info->dims[1];
    check_size(label, static_cast<std::uint64_t>(rows) * cols * 8, request);
    Mat_Rewind(mat.get());
    const std::unique_ptr<matvar_t, void (*)(matvar_t*)> var(Mat_VarRead(mat.get(), chosen.c_str()), Mat_VarFree);
    if (!var || var->data == nullptr) throw InputError(label + ": cannot read the variable's data (corrupt?)");
    auto value = [&](std::size_t i) -> double {
        switch (var->data_type) {
            case MAT_T_DOUBLE: return static_cast<const double*>(var->data)[i];
            case MAT_T_SINGLE: return static_cast<const float*>(var->data)[i];
            case MAT_T_INT8: return static_cast<const std::int8_t*>(var->data)[i];
            case MAT_T_UINT8: return static_cast<const std::uint8_t*>(var->data)[i];
            case MAT_T_INT16: return static_cast<const std::int16_t*>(var->data)[i];
            case MAT_T_UINT16: return static_cast<const std::uint16_t*>(var->data)[i];
            case MAT_T_INT32: return static_cast<const std::int32_t*>(var->data)[i];
            case MAT_T_UINT32: return static_cast<const std::uint32_t*>(var->data)[i];
            case MAT_T_INT64: return static_cast<double>(static_cast<const std::int64_t*>(var->data)[i]);
            case MAT_T_UINT64: return static_cast<double>(static_cast<const std::uint64_t*>(var->data)[i]);
            default: throw InputError(label + ": an element type that is not a number");
        }
    };
    if (rows == 1 || cols == 1) {  // a row or column vector: one column
        std::vector<double> column(rows * cols);
        for (std::size_t i = 0; i < column.size(); ++i) column[i] = value(i);
        return to_table(label, {}, {std::move(column)}, request);
    }
    auto columns = shaped(label, rows, cols, request);
    for (std::size_t c = 0; c < cols; ++c)
        for (std::size_t r = 0; r < rows; ++r) columns[c][r] = value(c * rows + r);  // column-major
    return to_table(label, {}, std::move(columns), request);
}

bool ends_with(const std::string& text, const std::string& suffix) {
    return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Table read_binary_table(const std::string& path, const std::string& name, const TableRequest& request) {
    const std::string head = first_bytes(path, 0, 128);
    if (head.compare(0, 6, "\x93NUMPY") == 0 || ends_with(path, ".npy")) {
        if (!name.empty()) throw InputError(path + ": an .npy file holds one array; give the file without :" + name);
        return read_npy(path, read_file(path, request), request);
    }
    if (head.compare(0, 4, "PK\x03\x04") == 0 || ends_with(path, ".npz")) return read_npz(path, name, request);
    if (head.compare(0, 10, "MATLAB 7.3") == 0 && is_hdf5(path)) return read_hdf5(path, name, request, true);
    if (head.compare(0, 10, "MATLAB 5.0") == 0 || ends_with(path, ".mat")) {
        if (is_hdf5(path)) return read_hdf5(path, name, request, true);
        return read_mat5(path, name, request);
    }
    if (is_hdf5(path) || ends_with(path, ".h5") || ends_with(path, ".hdf5")) return read_hdf5(path, name, request, false);
    throw InputError(path + ": '" + name + "' names an array inside a file, but " + path +
                     " is none of HDF5, .npy, .npz or .mat");
}

// The module's entry point (table.cpp's loader): 0 and *out, or the error's exit code
// (3 bad input, 2 usage, 1 failure) and its message. Nothing is thrown across dlopen.
extern "C" __attribute__((visibility("default"))) int otf_readers_module_read(
    const char* path, const char* name, const TableRequest* request, Table** out, char* error,
    std::size_t error_size) {
    try {
        *out = new Table(read_binary_table(path, name, *request));
        return 0;
    } catch (const InputError& e) {
        std::snprintf(error, error_size, "%s", e.what());
        return 3;
    } catch (const UsageError& e) {
        std::snprintf(error, error_size, "%s", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::snprintf(error, error_size, "%s", e.what());
        return 1;
    }
}

}  // namespace otf::cli
