// Layer control: see include/armrehab/control/.
namespace armrehab::control {}
