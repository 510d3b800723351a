// A pre-check of the sizes a MAT file claims, made before libmatio reads it. libmatio (1.5.23)
// trusts every size in a file: a variable header of a few bytes claiming a 1.7 GB name or a
// matrix of 10^9 elements makes it allocate and clear that much (fuzz/dataset_mat_fuzzer). This
// walks the variable headers with the file size in hand and names the first one that cannot be
// true. Internal to the dataset loader; declared here to be tested.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace phri {

/// The most dimensions a MAT variable may have here (MATLAB has no fixed limit; logs have 2).
inline constexpr int kMaxMatRank = 64;

/// "" when every variable header of the MAT file at `path` fits in the file, else what is wrong
/// ("variable 'u' (byte 484): ..."), without the path. v4 files (no text header): every
/// header must be plausible (type, imagf 0/1, a name of 1..4096 bytes) and its name and data
/// must fit in what is left of the file, read in the byte order matio will use (Mat4BigEndian).
/// v5 (decided as matio does, by the version and endian indicator at bytes 124..127, whatever
/// the text before them): every top-level element must fit in the file; for
/// a matrix also its dimensions (rank <= kMaxMatRank), its name, its number of elements (at
/// least one byte each) and, for cells, structs and objects, every matrix inside them (nested
/// at most 32 deep) must fit in the element. A compressed element (miCOMPRESSED) is inflated as
/// far as its header (whole, for cells and structs) and checked the same way, against the size
/// the inflated element claims, which may be at most 1032 times its compressed bytes (zlib's
/// largest ratio): matio allocates by those claims as soon as it lists the variables. v7.3
/// (HDF5) files are not examined. Unreadable files give "" (the caller's open reports them).
std::string FindMatLayoutProblem(const std::string& path);

/// The byte order libmatio reads the MAT v4 header at the start of `header` in (true: big
/// endian), decided from the type word alone as Mat_VarReadNextInfo4 does; nullopt when matio
/// would refuse the type. A check of the other fields must use this order, not any plausible one.
std::optional<bool> Mat4BigEndian(const std::string& header);

/// Whether a variable of `dims` can come from a file of `file_size` bytes: its element count
/// (without overflow) at most 1032 per byte of file, zlib's largest inflate ratio. A cap for
/// compressed variables, whose claimed dimensions only matio's inflate sees.
bool MatElementsPlausible(const std::size_t* dims, int rank, std::uintmax_t file_size);

}  // namespace phri
