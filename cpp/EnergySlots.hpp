/*************************************************************************
*  yade_ext — the O.energy terms of the contact law and their slots      *
*************************************************************************/
#pragma once

#include <core/EnergyTracker.hpp>
#include <string>

namespace yade {
namespace epa {

	// The energy names, built once: EnergyTracker::add takes a const std::string&, and a literal longer
	// than the small-string buffer ("plasticDissipation", "frictionDissipation") was a malloc and a free
	// per contact and step (perf: ~6 % of a dense 3D impact step).
	inline const std::string& elasticStoredName()
	{
		static const std::string s = "elasticStored";
		return s;
	}
	inline const std::string& plasticDissipationName()
	{
		static const std::string s = "plasticDissipation";
		return s;
	}
	inline const std::string& adhesionWorkName()
	{
		static const std::string s = "adhesionWork";
		return s;
	}
	inline const std::string& frictionDissipationName()
	{
		static const std::string s = "frictionDissipation";
		return s;
	}

	//! The tracker's slot of ``name`` in ``ix``, created if it is not there (also after O.energy.clear():
	//! never a stale slot). Not thread-safe (YADE's findId reads its name map outside its critical section).
	inline void lookUpEnergySlot(EnergyTracker& e, const std::string& name, int& ix, bool resetEveryStep)
	{
		const auto f = e.names.find(name);
		if (f != e.names.end()) ix = f->second;
		else {
			ix = -1;
			e.findId(name, ix, resetEveryStep);
		}
	}

	//! The four slots of the law's energies (elastic stored, reset every step; the others accumulated).
	inline void lookUpLawEnergySlots(EnergyTracker& e, int& elasticIx, int& plasticIx, int& adhesionIx, int& frictionIx)
	{
		lookUpEnergySlot(e, elasticStoredName(), elasticIx, true);
		lookUpEnergySlot(e, plasticDissipationName(), plasticIx, false);
		lookUpEnergySlot(e, adhesionWorkName(), adhesionIx, false);
		lookUpEnergySlot(e, frictionDissipationName(), frictionIx, false);
	}

} // namespace epa
} // namespace yade
