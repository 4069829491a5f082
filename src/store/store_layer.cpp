// Layer store: see include/armrehab/store/.
namespace armrehab::store {}
