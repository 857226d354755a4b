// A run killed while writing a time directory leaves the fluid's fields (or
// some of them) without the particle restart state <time>/dem/restart.bin,
// which is written after them, atomically (write, then rename). Started from
// such a directory, the particles would be filled again from demProperties
// and the bed silently lost. So, before the Time is created: with particles
// in the case and `startFrom latestTime`, a latest time directory (other than
// the first, which starts from the fills) without the restart state, whose
// particle write had begun (it has dem/) or whose previous write has one, is
// moved aside to <time>.incomplete (nothing is deleted), with a message,
// until the latest is complete; the run then starts from it and loses at most
// one write interval. Time directories of a run without particles (a fluid
// started first, particles added later) have neither and are left alone.
// With `startFrom startTime` naming an interrupted directory the run stops,
// naming it. Decomposed cases keep their times in processor*/ and are not
// checked here.
if (!args.parRunControl().parRun())
{
    const fileName casePath(args.path());
    const fileName demPropertiesPath(casePath/"constant"/"demProperties");
    const fileName controlDictPath(casePath/"system"/"controlDict");

    bool hasParticles = false;
    if (isFile(demPropertiesPath))
    {
        IFstream is(demPropertiesPath);
        const dictionary dict(is);
        hasParticles = dict.found("particles", keyType::LITERAL);
    }

    word startFrom("latestTime");
    scalar startTime = 0;
    if (hasParticles && isFile(controlDictPath))
    {
        IFstream is(controlDictPath);
        const dictionary dict(is);
        startFrom = dict.lookupOrDefault<word>("startFrom", "latestTime");
        startTime = dict.lookupOrDefault<scalar>("startTime", 0);
    }

    auto restartState = [&](const instant& t)
    {
        return casePath/t.name()/"dem"/"restart.bin";
    };
    // times[i] of a run that writes particle states, but without its own
    auto interrupted = [&](const instantList& times, const label i)
    {
        return
            i > 0
         && !isFile(restartState(times[i]))
         && (
                isDir(casePath/times[i].name()/"dem")
             || (i > 1 && isFile(restartState(times[i - 1])))
            );
    };

    while (hasParticles)
    {
        // findTimes lists "constant" first; only the time directories count
        instantList times(TimePaths::findTimes(casePath, "constant"));
        if (times.size() && times.first().name() == "constant")
        {
            times = instantList(SubList<instant>(times, times.size() - 1, 1));
        }
        if (times.size() < 2)
        {
            break;
        }
        if (startFrom == "latestTime")
        {
            const instant& latest = times.last();
            if (!interrupted(times, times.size() - 1))
            {
                break;
            }
            fileName aside(casePath/(latest.name() + ".incomplete"));
            for (label n = 2; exists(aside); ++n)
            {
                aside = casePath/(latest.name() + ".incomplete" + Foam::name(n));
            }
            Info<< "Time directory " << latest.name() << " has no particle"
                << " restart state (" << latest.name() << "/dem/restart.bin):"
                << " its write was interrupted. Moved to " << aside.name()
                << "; starting from " << times[times.size() - 2].name()
                << " (startFrom latestTime)" << nl << endl;
            if (!Foam::mv(casePath/latest.name(), aside))
            {
                FatalErrorInFunction
                    << "Cannot move the incomplete time directory "
                    << casePath/latest.name() << " to " << aside
                    << ": move or remove it by hand"
                    << exit(FatalError);
            }
        }
        else if (startFrom == "startTime")
        {
            const label i = TimePaths::findClosestTimeIndex(times, startTime);
            if (interrupted(times, i))
            {
                FatalErrorInFunction
                    << controlDictPath << ": startTime " << startTime
                    << " names the time directory " << times[i].name()
                    << ", which has no particle restart state ("
                    << times[i].name() << "/dem/restart.bin): its write was"
                    << " interrupted. Valid: a startTime whose directory has"
                    << " dem/restart.bin, or startFrom latestTime (which"
                    << " moves incomplete directories aside)"
                    << exit(FatalError);
            }
            break;
        }
        else
        {
            break;
        }
    }
}
