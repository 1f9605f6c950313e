// GpuRayCaster: the shaders of lib/shaders/ run through Vulkan compute, as an
// engine would run them: the view's node section uploaded as it is, the
// level table in a uniform buffer, rays and hits in storage buffers
// (docs/gpu.md). Of the view it uses the public API, and cast_options.h for
// what a cast's lod and node height mean.
#include "lsvdag/gpu.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <utility>

#include "gpu/level_rows.h"
#include "gpu/spirv.h"
#include "view/cast_options.h"

namespace lsvdag {

namespace {

// The push constants of lsvdag_common.glsl (std430: the doubles first).
struct PushConstants {
  double toLight[3];
  uint32_t rayCount;
  int32_t lod;
  int32_t levels;
  uint32_t voxels;
  int32_t nodeHeight;
  uint32_t shadows;
  uint32_t crossCount;
};
static_assert(sizeof(PushConstants) == 56, "push constants: 52 bytes, padded to 8");
constexpr uint32_t kPushBytes = 52;

// LsvdagHit of lsvdag_common.glsl.
struct GpuHit {
  double t;
  uint32_t cell[3];
  uint32_t flags;
  uint32_t node;
  uint32_t reserved;
};
static_assert(sizeof(GpuHit) == 32, "LsvdagHit is 32 bytes");
static_assert(sizeof(Ray) == 80, "lsvdag::Ray is the shader's LsvdagRay: ten doubles");

constexpr uint32_t kWorkgroup = 64;                              // local_size_x of lsvdag_cast.glsl
constexpr uint64_t kFenceTimeout = 600ull * 1000 * 1000 * 1000;  // 10 minutes, in ns

std::string vkText(VkResult r) {
  switch (r) {
    case VK_ERROR_OUT_OF_HOST_MEMORY:
      return "out of host memory";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
      return "out of device memory";
    case VK_ERROR_DEVICE_LOST:
      return "device lost";
    case VK_ERROR_INITIALIZATION_FAILED:
      return "initialization failed";
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      return "no compatible Vulkan driver";
    case VK_ERROR_FEATURE_NOT_PRESENT:
      return "feature not present";
    case VK_TIMEOUT:
      return "timed out";
    default:
      return "VkResult " + std::to_string(static_cast<int>(r));
  }
}

Status vkFail(const std::string& what, VkResult r) {
  return ioError("GPU: " + what + ": " + vkText(r));
}

#define LSVDAG_VK(call, what)                                        \
  do {                                                               \
    const VkResult vk_result_ = (call);                              \
    if (vk_result_ != VK_SUCCESS) return vkFail((what), vk_result_); \
  } while (0)

// An instance, destroyed with its owner.
struct Instance {
  VkInstance handle = VK_NULL_HANDLE;
  Instance() = default;
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  ~Instance() {
    if (handle != VK_NULL_HANDLE) vkDestroyInstance(handle, nullptr);
  }
  Status create() {
    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = "liblsvdag";
    app.pEngineName = "liblsvdag";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    info.pApplicationInfo = &app;
    const VkResult r = vkCreateInstance(&info, nullptr, &handle);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED) {
      handle = VK_NULL_HANDLE;
      return unsupportedFormat(
          "GPU: no Vulkan implementation (install a GPU driver, or Mesa's software one: "
          "mesa-vulkan-drivers)");
    }
    LSVDAG_VK(r, "cannot create a Vulkan instance");
    return Status::ok();
  }
};

struct Candidate {
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  GpuDevice info;
};

// The devices that can run the shaders, in Vulkan's order.
Result<std::vector<Candidate>> usableDevices(VkInstance instance) {
  uint32_t n = 0;
  LSVDAG_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr), "cannot list the devices");
  std::vector<VkPhysicalDevice> all(n);
  LSVDAG_VK(vkEnumeratePhysicalDevices(instance, &n, all.data()), "cannot list the devices");
  std::vector<Candidate> out;
  for (VkPhysicalDevice p : all) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(p, &props);
    VkPhysicalDeviceFeatures features;
    vkGetPhysicalDeviceFeatures(p, &features);
    if (!features.shaderFloat64 || !features.shaderInt64) continue;
    uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(p, &families, nullptr);
    std::vector<VkQueueFamilyProperties> fp(families);
    vkGetPhysicalDeviceQueueFamilyProperties(p, &families, fp.data());
    int family = -1;
    for (uint32_t f = 0; f < families && family < 0; ++f) {
      if (fp[f].queueFlags & VK_QUEUE_COMPUTE_BIT) family = static_cast<int>(f);
    }
    if (family < 0) continue;
    Candidate c;
    c.physical = p;
    c.queueFamily = static_cast<uint32_t>(family);
    c.info.index = static_cast<int>(out.size());
    c.info.name = props.deviceName;
    c.info.software = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    c.info.maxBufferBytes = props.limits.maxStorageBufferRange;
    const uint32_t v = props.driverVersion;
    c.info.driver = std::to_string(VK_API_VERSION_MAJOR(props.apiVersion)) + "." +
                    std::to_string(VK_API_VERSION_MINOR(props.apiVersion)) + " (driver " +
                    std::to_string(v) + ")";
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

Result<std::vector<GpuDevice>> gpuDevices() {
  Instance instance;
  LSVDAG_RETURN_IF_ERROR(instance.create());
  LSVDAG_ASSIGN_OR_RETURN(std::vector<Candidate> found, usableDevices(instance.handle));
  std::vector<GpuDevice> out;
  for (Candidate& c : found) out.push_back(std::move(c.info));
  return out;
}

// A buffer and its memory; mapped when host-visible.
struct GpuBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
};

struct GpuRayCaster::Impl {
  Instance instance;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkPhysicalDeviceMemoryProperties memory{};
  GpuDevice info;
  NodeEncoding encoding = NodeEncoding::kSvdag;
  int levels = 0, finestLod = 0;
  uint64_t voxels = 0;
  uint32_t crossCount = 0;
  size_t raysPerDispatch = 0;
  double seconds = 0;

  GpuBuffer nodes, cross, rows, rays, hits;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  VkShaderModule shader = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VkCommandPool commands = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    if (device == VK_NULL_HANDLE) return;
    vkDeviceWaitIdle(device);
    if (fence != VK_NULL_HANDLE) vkDestroyFence(device, fence, nullptr);
    if (commands != VK_NULL_HANDLE) vkDestroyCommandPool(device, commands, nullptr);
    if (pool != VK_NULL_HANDLE) vkDestroyDescriptorPool(device, pool, nullptr);
    if (pipeline != VK_NULL_HANDLE) vkDestroyPipeline(device, pipeline, nullptr);
    if (shader != VK_NULL_HANDLE) vkDestroyShaderModule(device, shader, nullptr);
    if (pipelineLayout != VK_NULL_HANDLE) vkDestroyPipelineLayout(device, pipelineLayout, nullptr);
    if (setLayout != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device, setLayout, nullptr);
    for (GpuBuffer* b : {&nodes, &cross, &rows, &rays, &hits}) release(*b);
    vkDestroyDevice(device, nullptr);
  }

  void release(GpuBuffer& b) {
    if (b.mapped != nullptr) vkUnmapMemory(device, b.memory);
    if (b.buffer != VK_NULL_HANDLE) vkDestroyBuffer(device, b.buffer, nullptr);
    if (b.memory != VK_NULL_HANDLE) vkFreeMemory(device, b.memory, nullptr);
    b = GpuBuffer{};
  }

  // A memory type allowed by `bits` with all of `want`, or -1.
  int memoryType(uint32_t bits, VkMemoryPropertyFlags want) const {
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
      if ((bits >> i & 1) && (memory.memoryTypes[i].propertyFlags & want) == want) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  // A buffer of `size` bytes; host-visible and mapped (`mapped` true), else
  // device-local only, to be filled by a copy from a staging buffer.
  Status makeBuffer(GpuBuffer& b, VkDeviceSize size, VkBufferUsageFlags usage, bool host,
                    const char* what) {
    b.size = std::max<VkDeviceSize>(size, 16);
    VkBufferCreateInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    bi.size = b.size;
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    LSVDAG_VK(vkCreateBuffer(device, &bi, nullptr, &b.buffer),
              std::string("cannot create the ") + what + " buffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer, &req);
    int type = -1;
    if (host) {
      // Cached memory reads back fast; coherent needs no flushes.
      type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                                VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      if (type < 0) {
        type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      }
    } else {
      type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    }
    if (type < 0) return ioError(std::string("GPU: no memory type for the ") + what + " buffer");
    VkMemoryAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = static_cast<uint32_t>(type);
    LSVDAG_VK(vkAllocateMemory(device, &alloc, nullptr, &b.memory),
              std::string("cannot allocate the ") + what + " buffer (" + std::to_string(size) +
                  " bytes)");
    LSVDAG_VK(vkBindBufferMemory(device, b.buffer, b.memory, 0),
              std::string("cannot bind the ") + what + " buffer");
    if (host) {
      LSVDAG_VK(vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped),
                std::string("cannot map the ") + what + " buffer");
    }
    return Status::ok();
  }

  // Waits for the one submission in flight.
  Status submitAndWait(const char* what) {
    VkSubmitInfo submit{};
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    LSVDAG_VK(vkResetFences(device, 1, &fence), "cannot reset a fence");
    LSVDAG_VK(vkQueueSubmit(queue, 1, &submit, fence), std::string("cannot submit ") + what);
    LSVDAG_VK(vkWaitForFences(device, 1, &fence, VK_TRUE, kFenceTimeout),
              std::string("waiting for ") + what);
    return Status::ok();
  }

  Status beginCommands() {
    LSVDAG_VK(vkResetCommandBuffer(cmd, 0), "cannot reset the command buffer");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    LSVDAG_VK(vkBeginCommandBuffer(cmd, &begin), "cannot record commands");
    return Status::ok();
  }

  // A device-local buffer filled with `bytes`, through a staging buffer.
  Status upload(GpuBuffer& b, const uint8_t* bytes, uint64_t size, VkBufferUsageFlags usage,
                const char* what) {
    // Whole words, and one more: the shaders read four bytes from any offset.
    const uint64_t padded = (size + 3) / 4 * 4 + 4;
    LSVDAG_RETURN_IF_ERROR(makeBuffer(b, padded, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                      /*host=*/false, what));
    GpuBuffer staging;
    Status s = makeBuffer(staging, b.size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, /*host=*/true, what);
    if (s.isOk()) {
      std::memset(staging.mapped, 0, static_cast<size_t>(staging.size));
      if (size > 0) std::memcpy(staging.mapped, bytes, static_cast<size_t>(size));
      s = beginCommands();
    }
    if (s.isOk()) {
      VkBufferCopy region{0, 0, b.size};
      vkCmdCopyBuffer(cmd, staging.buffer, b.buffer, 1, &region);
      const VkResult r = vkEndCommandBuffer(cmd);
      s = r == VK_SUCCESS ? submitAndWait(what) : vkFail("cannot record commands", r);
    }
    release(staging);
    return s;
  }

  Status init(const DagView& view, const GpuOptions& options);
  Status dispatch(const Ray* rays, size_t count, GpuHit* out, const PushConstants& pc);
};

Status GpuRayCaster::Impl::init(const DagView& view, const GpuOptions& options) {
  LSVDAG_ASSIGN_OR_RETURN(NodeSection section, view.nodeSection());
  if (options.raysPerDispatch == 0) {
    return invalidArgument("GpuOptions::raysPerDispatch must be at least 1");
  }
  LSVDAG_RETURN_IF_ERROR(instance.create());
  LSVDAG_ASSIGN_OR_RETURN(std::vector<Candidate> found, usableDevices(instance.handle));
  if (found.empty()) {
    return unsupportedFormat(
        "GPU: no Vulkan device with a compute queue, double-precision floats and 64-bit "
        "integers in shaders");
  }
  const Candidate* pick = nullptr;
  if (options.device >= 0) {
    if (options.device >= static_cast<int>(found.size())) {
      return invalidArgument("GPU: device " + std::to_string(options.device) + " of " +
                             std::to_string(found.size()) + " (lsvdag-render --gpu-list)");
    }
    pick = &found[static_cast<size_t>(options.device)];
  } else {
    for (const Candidate& c : found) {
      if (!c.info.software) {
        pick = &c;
        break;
      }
    }
    if (pick == nullptr) pick = &found.front();
  }
  physical = pick->physical;
  queueFamily = pick->queueFamily;
  info = pick->info;
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);

  // The level rows, and what the shader needs of the section's sizes.
  LSVDAG_ASSIGN_OR_RETURN(const detail::gpu::LevelRows levelRows,
                          detail::gpu::levelRowsOf(section));
  const uint64_t limit = info.maxBufferBytes;
  if (section.size > limit || section.size >= (uint64_t{1} << 32)) {
    return outOfRange("GPU: the node section (" + std::to_string(section.size) +
                      " bytes) is larger than one buffer of " + info.name + " can hold (" +
                      std::to_string(limit) + " bytes); open the view at a coarser lod");
  }
  encoding = section.encoding;
  levels = section.levels;
  finestLod = section.finestLod;
  voxels = section.voxels;
  crossCount = levelRows.crossCount;
  raysPerDispatch =
      std::min<uint64_t>(options.raysPerDispatch, limit / std::max(sizeof(Ray), sizeof(GpuHit)));

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo q{};
  q.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  q.queueFamilyIndex = queueFamily;
  q.queueCount = 1;
  q.pQueuePriorities = &priority;
  VkPhysicalDeviceFeatures features{};
  features.shaderFloat64 = VK_TRUE;
  features.shaderInt64 = VK_TRUE;
  VkDeviceCreateInfo d{};
  d.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  d.queueCreateInfoCount = 1;
  d.pQueueCreateInfos = &q;
  d.pEnabledFeatures = &features;
  LSVDAG_VK(vkCreateDevice(physical, &d, nullptr, &device), "cannot open " + info.name);
  vkGetDeviceQueue(device, queueFamily, 0, &queue);

  VkCommandPoolCreateInfo cp{};
  cp.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  cp.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cp.queueFamilyIndex = queueFamily;
  LSVDAG_VK(vkCreateCommandPool(device, &cp, nullptr, &commands), "cannot create a command pool");
  VkCommandBufferAllocateInfo ca{};
  ca.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ca.commandPool = commands;
  ca.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ca.commandBufferCount = 1;
  LSVDAG_VK(vkAllocateCommandBuffers(device, &ca, &cmd), "cannot allocate a command buffer");
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  LSVDAG_VK(vkCreateFence(device, &fi, nullptr, &fence), "cannot create a fence");

  // The node words and the cross-level entries, unchanged.
  LSVDAG_RETURN_IF_ERROR(upload(nodes, section.bytes, section.size,
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "node section"));
  LSVDAG_RETURN_IF_ERROR(upload(cross, levelRows.crossEntries, 4 * uint64_t{levelRows.crossCount},
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "cross-level entries"));
  LSVDAG_RETURN_IF_ERROR(upload(rows, reinterpret_cast<const uint8_t*>(levelRows.rows.data()),
                                sizeof(levelRows.rows), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                "level table"));
  LSVDAG_RETURN_IF_ERROR(makeBuffer(rays, raysPerDispatch * sizeof(Ray),
                                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, /*host=*/true, "ray"));
  LSVDAG_RETURN_IF_ERROR(makeBuffer(hits, raysPerDispatch * sizeof(GpuHit),
                                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, /*host=*/true, "hit"));

  // Bindings 0-4 of lsvdag_common.glsl.
  VkDescriptorSetLayoutBinding bindings[5]{};
  for (uint32_t i = 0; i < 5; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType =
        i == 2 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo sl{};
  sl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  sl.bindingCount = 5;
  sl.pBindings = bindings;
  LSVDAG_VK(vkCreateDescriptorSetLayout(device, &sl, nullptr, &setLayout),
            "cannot create the descriptor set layout");
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, kPushBytes};
  VkPipelineLayoutCreateInfo pl{};
  pl.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &setLayout;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &push;
  LSVDAG_VK(vkCreatePipelineLayout(device, &pl, nullptr, &pipelineLayout),
            "cannot create the pipeline layout");

  const detail::gpu::Spirv code = detail::gpu::spirvOf(encoding);
  VkShaderModuleCreateInfo sm{};
  sm.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  sm.codeSize = code.words * 4;
  sm.pCode = code.data;
  LSVDAG_VK(vkCreateShaderModule(device, &sm, nullptr, &shader), "cannot load the shader");
  VkComputePipelineCreateInfo cpi{};
  cpi.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  cpi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpi.stage.module = shader;
  cpi.stage.pName = "main";
  cpi.layout = pipelineLayout;
  LSVDAG_VK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &cpi, nullptr, &pipeline),
            std::string("cannot build the pipeline of the ") + encodingName(encoding) + " shader");

  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4},
                                   {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
  VkDescriptorPoolCreateInfo dp{};
  dp.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  dp.maxSets = 1;
  dp.poolSizeCount = 2;
  dp.pPoolSizes = sizes;
  LSVDAG_VK(vkCreateDescriptorPool(device, &dp, nullptr, &pool), "cannot create a descriptor pool");
  VkDescriptorSetAllocateInfo da{};
  da.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  da.descriptorPool = pool;
  da.descriptorSetCount = 1;
  da.pSetLayouts = &setLayout;
  LSVDAG_VK(vkAllocateDescriptorSets(device, &da, &set), "cannot allocate the descriptor set");
  VkDescriptorBufferInfo bi[5] = {{nodes.buffer, 0, VK_WHOLE_SIZE},
                                  {cross.buffer, 0, VK_WHOLE_SIZE},
                                  {rows.buffer, 0, VK_WHOLE_SIZE},
                                  {rays.buffer, 0, VK_WHOLE_SIZE},
                                  {hits.buffer, 0, VK_WHOLE_SIZE}};
  VkWriteDescriptorSet writes[5]{};
  for (uint32_t i = 0; i < 5; ++i) {
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = bindings[i].descriptorType;
    writes[i].pBufferInfo = &bi[i];
  }
  vkUpdateDescriptorSets(device, 5, writes, 0, nullptr);
  return Status::ok();
}

Status GpuRayCaster::Impl::dispatch(const Ray* in, size_t count, GpuHit* out,
                                    const PushConstants& pc) {
  std::memcpy(rays.mapped, in, count * sizeof(Ray));
  LSVDAG_RETURN_IF_ERROR(beginCommands());
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout, 0, 1, &set, 0,
                          nullptr);
  vkCmdPushConstants(cmd, pipelineLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, kPushBytes, &pc);
  vkCmdDispatch(cmd, static_cast<uint32_t>((count + kWorkgroup - 1) / kWorkgroup), 1, 1);
  // The hits are read by the host after the fence.
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                       &barrier, 0, nullptr, 0, nullptr);
  LSVDAG_VK(vkEndCommandBuffer(cmd), "cannot record commands");
  LSVDAG_RETURN_IF_ERROR(submitAndWait("the ray casting"));
  std::memcpy(out, hits.mapped, count * sizeof(GpuHit));
  return Status::ok();
}

GpuRayCaster::GpuRayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpuRayCaster::GpuRayCaster(GpuRayCaster&&) noexcept = default;
GpuRayCaster& GpuRayCaster::operator=(GpuRayCaster&&) noexcept = default;
GpuRayCaster::~GpuRayCaster() = default;

Result<GpuRayCaster> GpuRayCaster::create(const DagView& view, const GpuOptions& options) {
  auto impl = std::make_unique<Impl>();
  LSVDAG_RETURN_IF_ERROR(impl->init(view, options));
  return GpuRayCaster(std::move(impl));
}

const GpuDevice& GpuRayCaster::device() const { return impl_->info; }
NodeEncoding GpuRayCaster::encoding() const { return impl_->encoding; }
double GpuRayCaster::lastSeconds() const { return impl_->seconds; }

Status GpuRayCaster::castRays(const Ray* rays, size_t count, RayHit* hits,
                              const RayCastOptions& options) {
  Impl& v = *impl_;
  v.seconds = 0;
  if (count == 0) return Status::ok();
  const int H = detail::servedLod(options.lod, v.finestLod, v.levels);
  PushConstants pc{};
  for (size_t a = 0; a < 3; ++a) pc.toLight[a] = options.toLight[a];
  pc.lod = H;
  pc.levels = v.levels;
  pc.voxels = v.voxels > 0 ? 1 : 0;
  // As DagView::castRays(): a node height the view serves, at or above the lod.
  const int g = options.nodeHeight;
  pc.nodeHeight = detail::namesNodesOf(g, H, v.finestLod, v.levels) ? g : -1;
  pc.shadows = options.shadows ? 1 : 0;
  pc.crossCount = v.crossCount;
  std::vector<GpuHit> out(std::min(count, v.raysPerDispatch));
  const auto start = std::chrono::steady_clock::now();
  for (size_t first = 0; first < count; first += v.raysPerDispatch) {
    const size_t n = std::min(v.raysPerDispatch, count - first);
    pc.rayCount = static_cast<uint32_t>(n);
    LSVDAG_RETURN_IF_ERROR(v.dispatch(rays + first, n, out.data(), pc));
    for (size_t i = 0; i < n; ++i) {
      const GpuHit& h = out[i];
      RayHit& r = hits[first + i];
      r = RayHit{};
      r.hit = (h.flags & 1u) != 0;
      r.corrupt = (h.flags & 2u) != 0;
      r.shadowed = (h.flags & 4u) != 0;
      if (!r.hit) continue;
      r.t = h.t;
      r.lod = static_cast<int>(h.flags >> 8 & 0xFFu);
      r.cell = {h.cell[0], h.cell[1], h.cell[2]};
      const uint32_t axis = h.flags >> 4 & 3u;
      if (axis != 0) r.normal[axis - 1] = (h.flags & 64u) != 0 ? -1 : 1;
      r.node = h.node == 0xFFFFFFFFu ? kNoNode : h.node;
    }
  }
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return Status::ok();
}

}  // namespace lsvdag
