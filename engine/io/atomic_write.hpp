#pragma once
// The one way every stage writes a text or binary output file (a report, a CSV, diff.json, a
// cache): a temporary file beside the target, every write checked, flushed, fsynced and closed,
// then renamed over the target. A killed writer leaves the previous file or none, never a partial
// one; a failed write (disk full, quota, I/O error) throws bb::UserError naming the file, the step
// that failed and the system's reason (errno), deletes the temporary file and leaves the target
// as it was, byte for byte. While it exists the temporary file is listed in the partial-file
// registry (io/partial_files.hpp), so that a process stopped by a signal removes it too. Its name
// is `<path>.part.<pid>.<n>`: two writers of one target (two sweeps saving one shared approach)
// never share it.
// HDF5 files have their own commit with the same rules (h5::AtomicFile in io/h5.hpp).
#include <string>
#include <string_view>

namespace bb::io {

// `what` names the file in the message ("the report", "the shared approach"); empty: the path
// alone. `mode` is the new file's permission bits before the umask (0777 for a script).
void write_file_atomically(const std::string& path, std::string_view bytes,
                           const std::string& what = "", unsigned mode = 0666);

}  // namespace bb::io
