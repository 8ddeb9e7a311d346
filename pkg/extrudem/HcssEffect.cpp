// extrudem — effect base class, parameter checks, and the Python conversion of effect lists.
#include <pkg/extrudem/HcssEffect.hpp>
#include <boost/python.hpp>
#include <sstream>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((HcssEffect));

void hcssRequire(bool ok, const char* klass, const char* attribute, Real value, const char* range)
{
	if (ok) return;
	std::ostringstream msg;
	msg.precision(6);
	msg << klass << "." << attribute << "=" << value << ": must be " << range;
	throw std::invalid_argument(msg.str());
}

void hcssRequireStrength(const HcssEffect& e, Real value, const char* klass, const char* units)
{
	std::ostringstream range;
	range.precision(6);
	range << "in [" << e.strengthRange[0] << ", " << e.strengthRange[1] << "]" << (*units ? " " : "") << units;
	hcssRequire(value >= e.strengthRange[0] && value <= e.strengthRange[1], klass, e.strength.c_str(), value, range.str().c_str());
}

namespace {
	using EffectList = std::vector<shared_ptr<HcssEffect>>;

	// Law2_...::effects is a std::vector of effects: let Python read and assign it as a list.
	struct EffectListToPython {
		static PyObject* convert(const EffectList& v)
		{
			boost::python::list ret;
			for (const auto& e : v)
				ret.append(e);
			return boost::python::incref(ret.ptr());
		}
	};
	struct EffectListFromPython {
		EffectListFromPython() { boost::python::converter::registry::push_back(&convertible, &construct, boost::python::type_id<EffectList>()); }
		static void* convertible(PyObject* obj) { return (PySequence_Check(obj) && PyObject_HasAttrString(obj, "__len__")) ? obj : nullptr; }
		static void  construct(PyObject* obj, boost::python::converter::rvalue_from_python_stage1_data* data)
		{
			void* storage = ((boost::python::converter::rvalue_from_python_storage<EffectList>*)data)->storage.bytes;
			auto* v       = new (storage) EffectList();
			for (Py_ssize_t i = 0; i < PySequence_Size(obj); i++) {
				boost::python::object item(boost::python::handle<>(PySequence_GetItem(obj, i)));
				v->push_back(boost::python::extract<shared_ptr<HcssEffect>>(item));
			}
			data->convertible = storage;
		}
	};
	struct RegisterEffectListConverters {
		RegisterEffectListConverters()
		{
			EffectListFromPython();
			boost::python::to_python_converter<EffectList, EffectListToPython>();
		}
	} registerEffectListConverters;
}

} // namespace yade
