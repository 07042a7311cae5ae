// The power-cut VFS: a shim over the unix VFS (https://sqlite.org/vfs.html,
// https://sqlite.org/c3ref/io_methods.html). Every method forwards to the real file; writes,
// syncs, truncations and deletions are counted and refused once the power is cut.
#include "tests/db/power_cut_vfs.h"

#include <sqlite3.h>

#include <fstream>
#include <random>
#include <stdexcept>

namespace physiod::test {
namespace {

// Our file object; SQLite allocates szOsFile bytes, the real unix file follows it.
struct ShimFile {
  sqlite3_file base;
  sqlite3_file* real;
  const char* path;  // SQLite keeps the name valid until xClose (sqlite3_vfs.xOpen); null: not tracked
};

sqlite3_vfs* g_unix = nullptr;  // the wrapped VFS; set once at registration

ShimFile* shim(sqlite3_file* f) { return reinterpret_cast<ShimFile*>(f); }

std::string read_all(sqlite3_file* real) {
  sqlite3_int64 size = 0;
  if (real->pMethods->xFileSize(real, &size) != SQLITE_OK) throw std::runtime_error("powercut: xFileSize failed");
  std::string content(static_cast<std::size_t>(size), '\0');
  if (size > 0 && real->pMethods->xRead(real, content.data(), static_cast<int>(size), 0) != SQLITE_OK)
    throw std::runtime_error("powercut: xRead of the whole file failed");
  return content;
}

int x_close(sqlite3_file* f) {
  const int rc = shim(f)->real->pMethods->xClose(shim(f)->real);
  return rc;
}
int x_read(sqlite3_file* f, void* buf, int n, sqlite3_int64 off) {
  return shim(f)->real->pMethods->xRead(shim(f)->real, buf, n, off);
}
int x_write(sqlite3_file* f, const void* buf, int n, sqlite3_int64 off) {
  if (!PowerCutVfs::instance().on_write()) return SQLITE_IOERR_WRITE;
  const int rc = shim(f)->real->pMethods->xWrite(shim(f)->real, buf, n, off);
  if (rc == SQLITE_OK && shim(f)->path) PowerCutVfs::instance().record_write(shim(f)->path, off, buf, n);
  return rc;
}
int x_truncate(sqlite3_file* f, sqlite3_int64 size) {
  if (!PowerCutVfs::instance().may_change()) return SQLITE_IOERR_TRUNCATE;
  const int rc = shim(f)->real->pMethods->xTruncate(shim(f)->real, size);
  if (rc == SQLITE_OK && shim(f)->path) PowerCutVfs::instance().record_truncate(shim(f)->path, size);
  return rc;
}
int x_sync(sqlite3_file* f, int flags) {
  if (!PowerCutVfs::instance().may_change()) return SQLITE_IOERR_FSYNC;
  const int rc = shim(f)->real->pMethods->xSync(shim(f)->real, flags);
  if (rc == SQLITE_OK && shim(f)->path) PowerCutVfs::instance().on_sync(shim(f)->path, read_all(shim(f)->real));
  return rc;
}
int x_file_size(sqlite3_file* f, sqlite3_int64* size) {
  return shim(f)->real->pMethods->xFileSize(shim(f)->real, size);
}
int x_lock(sqlite3_file* f, int level) { return shim(f)->real->pMethods->xLock(shim(f)->real, level); }
int x_unlock(sqlite3_file* f, int level) { return shim(f)->real->pMethods->xUnlock(shim(f)->real, level); }
int x_check_reserved(sqlite3_file* f, int* out) {
  return shim(f)->real->pMethods->xCheckReservedLock(shim(f)->real, out);
}
int x_file_control(sqlite3_file* f, int op, void* arg) {
  return shim(f)->real->pMethods->xFileControl(shim(f)->real, op, arg);
}
int x_sector_size(sqlite3_file* f) { return shim(f)->real->pMethods->xSectorSize(shim(f)->real); }
int x_device_characteristics(sqlite3_file* f) { return shim(f)->real->pMethods->xDeviceCharacteristics(shim(f)->real); }
int x_shm_map(sqlite3_file* f, int region, int size, int extend, void volatile** out) {
  return shim(f)->real->pMethods->xShmMap(shim(f)->real, region, size, extend, out);
}
int x_shm_lock(sqlite3_file* f, int offset, int n, int flags) {
  return shim(f)->real->pMethods->xShmLock(shim(f)->real, offset, n, flags);
}
void x_shm_barrier(sqlite3_file* f) { shim(f)->real->pMethods->xShmBarrier(shim(f)->real); }
int x_shm_unmap(sqlite3_file* f, int delete_flag) {
  return shim(f)->real->pMethods->xShmUnmap(shim(f)->real, delete_flag);
}

// Version 2: shared memory, but no memory-mapped I/O (xFetch), so that every write to
// the database file goes through x_write.
constexpr int kIoMethodsVersion = 2;
const sqlite3_io_methods kMethods = {kIoMethodsVersion,
                                     x_close,
                                     x_read,
                                     x_write,
                                     x_truncate,
                                     x_sync,
                                     x_file_size,
                                     x_lock,
                                     x_unlock,
                                     x_check_reserved,
                                     x_file_control,
                                     x_sector_size,
                                     x_device_characteristics,
                                     x_shm_map,
                                     x_shm_lock,
                                     x_shm_barrier,
                                     x_shm_unmap,
                                     nullptr,
                                     nullptr};

int v_open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* f, int flags, int* out_flags) {
  ShimFile* s = shim(f);
  s->real = reinterpret_cast<sqlite3_file*>(s + 1);
  s->path = nullptr;
  const int rc = g_unix->xOpen(g_unix, name, s->real, flags, out_flags);
  if (rc != SQLITE_OK) {
    s->base.pMethods = nullptr;
    return rc;
  }
  s->base.pMethods = &kMethods;
  const bool durable = (flags & (SQLITE_OPEN_MAIN_DB | SQLITE_OPEN_WAL | SQLITE_OPEN_MAIN_JOURNAL)) != 0;
  if (name && durable) {
    s->path = name;
    PowerCutVfs::instance().on_open(name, read_all(s->real), (flags & SQLITE_OPEN_MAIN_DB) != 0);
  }
  return SQLITE_OK;
}
int v_delete(sqlite3_vfs*, const char* name, int sync_dir) {
  if (!PowerCutVfs::instance().may_change()) return SQLITE_IOERR_DELETE;
  PowerCutVfs::instance().on_delete(name);
  return g_unix->xDelete(g_unix, name, sync_dir);
}
int v_access(sqlite3_vfs*, const char* name, int flags, int* out) { return g_unix->xAccess(g_unix, name, flags, out); }
int v_full_pathname(sqlite3_vfs*, const char* name, int n, char* out) {
  return g_unix->xFullPathname(g_unix, name, n, out);
}
int v_randomness(sqlite3_vfs*, int n, char* out) { return g_unix->xRandomness(g_unix, n, out); }
int v_sleep(sqlite3_vfs*, int us) { return g_unix->xSleep(g_unix, us); }
int v_current_time(sqlite3_vfs*, double* out) { return g_unix->xCurrentTime(g_unix, out); }
int v_last_error(sqlite3_vfs*, int n, char* out) { return g_unix->xGetLastError(g_unix, n, out); }
int v_current_time_int64(sqlite3_vfs*, sqlite3_int64* out) { return g_unix->xCurrentTimeInt64(g_unix, out); }

sqlite3_vfs make_vfs() {
  g_unix = sqlite3_vfs_find("unix");
  if (!g_unix) throw std::runtime_error("powercut: no unix VFS to wrap");
  sqlite3_vfs v{};
  v.iVersion = 2;  // up to xCurrentTimeInt64; no system-call overrides
  v.szOsFile = static_cast<int>(sizeof(ShimFile)) + g_unix->szOsFile;
  v.mxPathname = g_unix->mxPathname;
  v.zName = PowerCutVfs::kName;
  v.xOpen = v_open;
  v.xDelete = v_delete;
  v.xAccess = v_access;
  v.xFullPathname = v_full_pathname;
  // Loadable extensions are not used by the tests; the unix ones ignore their VFS argument.
  v.xDlOpen = g_unix->xDlOpen;
  v.xDlError = g_unix->xDlError;
  v.xDlSym = g_unix->xDlSym;
  v.xDlClose = g_unix->xDlClose;
  v.xRandomness = v_randomness;
  v.xSleep = v_sleep;
  v.xCurrentTime = v_current_time;
  v.xGetLastError = v_last_error;
  v.xCurrentTimeInt64 = v_current_time_int64;
  return v;
}

}  // namespace

PowerCutVfs& PowerCutVfs::instance() {
  static PowerCutVfs vfs;
  static sqlite3_vfs registered = make_vfs();
  static const int rc = sqlite3_vfs_register(&registered, /*makeDflt=*/0);
  if (rc != SQLITE_OK) throw std::runtime_error("powercut: sqlite3_vfs_register failed");
  return vfs;
}

void PowerCutVfs::reset() {
  std::lock_guard lk(mutex_);
  synced_.clear();
  unsynced_.clear();
  main_dbs_.clear();
  writes_ = syncs_ = cut_at_write_ = 0;
  cut_ = false;
}

void PowerCutVfs::arm(std::uint64_t writes_before_cut) {
  std::lock_guard lk(mutex_);
  cut_at_write_ = writes_ + writes_before_cut;
}

bool PowerCutVfs::power_is_cut() const {
  std::lock_guard lk(mutex_);
  return cut_;
}
std::uint64_t PowerCutVfs::writes() const {
  std::lock_guard lk(mutex_);
  return writes_;
}
std::uint64_t PowerCutVfs::syncs() const {
  std::lock_guard lk(mutex_);
  return syncs_;
}

void PowerCutVfs::on_open(const std::string& path, const std::string& content, bool main_db) {
  std::lock_guard lk(mutex_);
  // The content a file had when first seen is taken as durable (it predates the test).
  synced_.try_emplace(path, content);
  if (main_db) main_dbs_.insert(path);
}

bool PowerCutVfs::on_write() {
  std::lock_guard lk(mutex_);
  if (cut_) return false;
  ++writes_;
  if (cut_at_write_ != 0 && writes_ >= cut_at_write_) {
    cut_ = true;
    return false;
  }
  return true;
}

bool PowerCutVfs::may_change() const {
  std::lock_guard lk(mutex_);
  return !cut_;
}

void PowerCutVfs::on_sync(const std::string& path, const std::string& content) {
  std::lock_guard lk(mutex_);
  ++syncs_;
  synced_[path] = content;
  unsynced_.erase(path);
}

void PowerCutVfs::record_write(const std::string& path, std::int64_t offset, const void* data, int bytes) {
  std::lock_guard lk(mutex_);
  unsynced_[path].push_back(
      Change{offset, std::string(static_cast<const char*>(data), static_cast<std::size_t>(bytes))});
}

void PowerCutVfs::record_truncate(const std::string& path, std::int64_t size) {
  std::lock_guard lk(mutex_);
  unsynced_[path].push_back(Change{size, std::nullopt});
}

void PowerCutVfs::on_delete(const std::string& path) {
  std::lock_guard lk(mutex_);
  synced_.erase(path);
  unsynced_.erase(path);
}

void PowerCutVfs::restore_synced_images() { restore(nullptr); }

void PowerCutVfs::restore_synced_images(std::mt19937& keep_some_unsynced_writes) {
  restore(&keep_some_unsynced_writes);
}

void PowerCutVfs::restore(std::mt19937* keep) {
  std::lock_guard lk(mutex_);
  std::bernoulli_distribution reached_the_disk(0.5);
  for (auto [path, content] : synced_) {
    if (keep) {
      for (const Change& c : unsynced_[path]) {
        if (!reached_the_disk(*keep)) continue;
        const auto at = static_cast<std::size_t>(c.offset_or_size);
        if (!c.data) {
          content.resize(at);
        } else {
          if (content.size() < at + c.data->size()) content.resize(at + c.data->size(), '\0');
          content.replace(at, c.data->size(), *c.data);
        }
      }
    }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    if (!out) throw std::runtime_error("powercut: cannot restore " + path);
  }
  for (const std::string& db : main_dbs_) std::filesystem::remove(db + "-shm");
  unsynced_.clear();
  cut_ = false;
  cut_at_write_ = 0;
}

}  // namespace physiod::test
