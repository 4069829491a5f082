// Layer safety: see include/armrehab/safety/.
namespace armrehab::safety {}
