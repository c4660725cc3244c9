// A VkPipelineCache backed by a file: loaded when the cache is made, written back (atomically:
// a temporary name, then a rename) after each pipeline it served. The driver checks the data's
// header (vendor, device, cache UUID) and ignores data of another driver or version.
#pragma once
#include <vulkan/vulkan.h>

#include <string>

namespace rhi {

class PipelineCache {
 public:
  PipelineCache(VkDevice device, std::string path);
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  VkPipelineCache handle() const { return cache_; }
  const std::string& path() const { return path_; }
  size_t loaded_bytes() const { return loaded_bytes_; }
  // Writes the cache's data to the file; a failure to write is ignored (the cache only saves
  // time, it is never needed).
  void save() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  std::string path_;
  size_t loaded_bytes_ = 0;
};

}  // namespace rhi
