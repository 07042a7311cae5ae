// A test VFS ("powercut") that wraps SQLite's default unix VFS and simulates a power cut:
// it keeps, for every file opened through it, the file's content as of its last xSync
// (what a disk guarantees to have after a power loss), counts xWrite calls and, once armed,
// "cuts the power" at the N-th write: from then on every write, sync, truncate and delete
// fails with SQLITE_IOERR, as on a device that is gone. restore_synced_images() then
// puts every file back to its last synced content and removes the -shm files (shared
// memory does not survive a power cut), so that the database can be reopened with the
// normal VFS as after a reboot.
//
// Two models of what survives (https://sqlite.org/atomiccommit.html#_hardware_assumptions:
// writes reach the disk in any order, nothing written before a completed fsync is lost):
//   - every unsynced write is lost (restore_synced_images()), or
//   - a random subset of the unsynced writes reached the disk, in any order
//     (restore_synced_images(rng)): each write since the file's last sync is kept or lost
//     with probability 1/2, whole (a page, as SQLite writes them).
// File deletion is taken as durable at once.
//
// Registered once, by name, for the life of the test process (sqlite3_vfs_register).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace physiod::test {

class PowerCutVfs {
 public:
  static constexpr const char* kName = "powercut";

  // Registers the VFS on first use and returns it.
  static PowerCutVfs& instance();

  // Forgets every file image and counter, and restores the power.
  void reset();
  // Cuts the power at the writes_before_cut-th xWrite from now (1: the next one).
  void arm(std::uint64_t writes_before_cut);
  bool power_is_cut() const;
  std::uint64_t writes() const;
  std::uint64_t syncs() const;

  // The reboot: every file back to its last synced content (plus, with an rng, a random
  // subset of the writes since), -shm files removed, power on.
  void restore_synced_images();
  void restore_synced_images(std::mt19937& keep_some_unsynced_writes);

  // Called by the VFS methods.
  void on_open(const std::string& path, const std::string& content, bool main_db);
  bool on_write();  // false: the power is cut
  void record_write(const std::string& path, std::int64_t offset, const void* data, int bytes);
  void record_truncate(const std::string& path, std::int64_t size);
  bool may_change() const;
  void on_sync(const std::string& path, const std::string& content);
  void on_delete(const std::string& path);

 private:
  PowerCutVfs() = default;
  // One change since a file's last sync: a write, or a truncation (no data).
  struct Change {
    std::int64_t offset_or_size = 0;
    std::optional<std::string> data;
  };
  void restore(std::mt19937* keep);

  mutable std::mutex mutex_;
  std::map<std::string, std::string> synced_;
  std::map<std::string, std::vector<Change>> unsynced_;
  std::set<std::string> main_dbs_;
  std::uint64_t writes_ = 0;
  std::uint64_t syncs_ = 0;
  std::uint64_t cut_at_write_ = 0;  // 0: not armed
  bool cut_ = false;
};

}  // namespace physiod::test
