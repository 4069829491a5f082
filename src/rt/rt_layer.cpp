// Layer rt: see include/armrehab/rt/.
namespace armrehab::rt {}
