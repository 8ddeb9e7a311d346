// extrudem — the slot for optional physical effects of the hard-core/soft-shell law.
#pragma once

#include <core/Body.hpp>
#include <core/State.hpp>
#include <lib/serialization/Serializable.hpp>
#include <pkg/extrudem/HcssPhys.hpp>

namespace yade {

class Scene;

//! Kinematics of one contact in one step, computed once by the law and shared by all parts.
struct HcssKinematics {
	Real         overlap;        //!< shell overlap h [m] (> 0 when shells overlap)
	Real         gap;            //!< -h [m]
	Real         dOverlap;       //!< h - h_prev [m]
	Real         normalVelocity; //!< dh/dt [m/s], > 0 when closing
	Vector3r     normal;         //!< unit normal, from body 1 to body 2
	Vector3r     shearIncrement; //!< relative tangential displacement in this step [m]
	Real         shearSpeed;     //!< |shearIncrement|/dt [m/s]
	Vector3r     relAngVel;      //!< angular velocity of body 2 minus body 1 [rad/s]
	Real         coreRadius;     //!< R* [m], harmonic-mean core radius (the core radius at a wall)
	Real         filmThickness;  //!< paste film between the cores [m], bounded below by h_c/2
	Real         dt;             //!< time step [s]
	Real         time;           //!< simulation time [s]
	bool         wall;           //!< the other body is a wall
	const State* state1;         //!< body states; null when the law has no effects (no look-up then)
	const State* state2;
	Body::id_t   id1;            //!< the interaction's bodies (for effects that sum over a body's contacts)
	Body::id_t   id2;
	Scene*       scene;          //!< the scene (for effects that look up bodies)
};

//! Strengths of the contact in this step; effects may scale them before the forces are computed.
struct HcssStrength {
	Real shearYieldStatic;  //!< [N], tau_s A
	Real shearYieldDynamic; //!< [N], tau_0 A
	Real shearViscosity;    //!< [N s/m], mu_p A / film
	Real coreFriction;      //!< [-], tan(phi) on the core part of the normal force (wall: on all of it)
	Real tensionScale;      //!< [-], multiplies the tension envelope
	Real wallYield;         //!< [N], paste yield force at a wall, added to its Coulomb friction (0: the paper's walls)
	Real wallViscosity;     //!< [N s/m], times the sliding speed at a wall (0: the paper's walls)
};

//! Forces of the contact in this step (compression positive); effects may add to them.
struct HcssForces {
	Real     normal;  //!< total normal force [N], > 0 repulsive
	Vector3r shear;   //!< shear force as YADE's shearForce convention (sustained by body 2) [N]
	Vector3r torque1; //!< extra torque on body 1 [N m]
	Vector3r torque2; //!< extra torque on body 2 [N m]
};

/*! Base class of an optional physical effect (the model's extension point).

A new effect is one small .cpp/.hpp pair deriving from this class: override the hooks it needs,
``stateSize`` if it keeps per-contact state, and ``postLoad`` to validate its parameters.
*/
class HcssEffect : public Serializable {
public:
	//! Number of Reals this effect keeps per contact (in HcssPhys::effectState).
	virtual int stateSize() const { return 0; }
	//! Before the forces: scale the contact's strengths (e.g. structural build-up at rest).
	virtual void adjustStrength(const HcssKinematics&, const HcssPhys&, HcssStrength&, Real* /*state*/) const { }
	//! After the forces: add forces or torques (e.g. rolling resistance).
	virtual void addForces(const HcssKinematics&, const HcssPhys&, HcssForces&, Real* /*state*/) const { }
	//! After the interaction loop, once per step (engine HcssEffectsEndStep): change bodies, e.g. move paste
	//! between particles. The only hook that may change a body's shape or mass: nothing else runs meanwhile.
	virtual void endStep(Scene*) const { }
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(HcssEffect, Serializable,
		"Base class of an optional effect of :yref:`Law2_ScGeom_HcssPhys_HardCoreSoftShell` (list ``effects``). "
		"The law computes the contact kinematics once, then calls each effect's ``adjustStrength`` (before the "
		"shell, core, bridge and tangential forces) and ``addForces`` (after them); :yref:`HcssEffectsEndStep` calls its "
		"``endStep`` once per step after the interaction loop, where it may change the bodies. An effect may keep "
		"``stateSize()`` numbers per contact in :yref:`HcssPhys.effectState` and sees whether the other body "
		"is a wall. A subclass validates its own parameters.",
		((bool, enabled, true, , "Switch the effect off without removing it."))
		((bool, atWalls, true, , "Apply the effect at particle–wall contacts too."))
		((std::string, strength, "", Attr::readonly, "Name of the attribute that is the effect's strength: the one a diagnosis probes and fits (set by each subclass)."))
		((Vector2r, strengthRange, Vector2r(0, 0), Attr::readonly, "Physical range [low, high] of the strength, in its attribute's units (set by each subclass; the class refuses values outside it)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(HcssEffect);

//! Throws std::invalid_argument (Python ValueError): "<Class>.<attribute>=<value>: must be <range>".
void hcssRequire(bool ok, const char* klass, const char* attribute, Real value, const char* range);
//! hcssRequire for the strength: ``value`` in the effect's ``strengthRange``, the message naming it.
void hcssRequireStrength(const HcssEffect& effect, Real value, const char* klass, const char* units);

} // namespace yade
