#pragma once
// The files this process is writing and has not finished (the `.part` files of atomic writes):
// a process stopped by a signal deletes them before it exits, so that an interrupted run leaves
// neither a result nor a partial file behind. Thread-safe.
#include <string>
#include <vector>

namespace bb::io {

void add_partial_file(const std::string& path);
void drop_partial_file(const std::string& path);  // finished or removed by its writer
std::vector<std::string> partial_files();
// Deletes every listed file and empties the list; returns how many existed.
size_t delete_partial_files();

}  // namespace bb::io
