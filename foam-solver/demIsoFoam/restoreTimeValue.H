// A restart continues from the time value the interrupted run held, not from
// the one its directory name spells: OpenFOAM's Time takes the start time
// from the name ("0.005", 6 digits), which is one unit in the last place off
// the sum of time steps the run reached (0.00500000000000000097), and that
// difference would show in every later time value (particle output, time-
// dependent boundary conditions). <time>/uniform/time keeps the value with
// all its digits; it is used when it names the same time.
{
    IOdictionary timeDict
    (
        IOobject
        (
            "time",
            runTime.timeName(),
            "uniform",
            runTime,
            IOobject::READ_IF_PRESENT,
            IOobject::NO_WRITE,
            false
        )
    );

    scalar storedValue = 0;
    if
    (
        timeDict.readIfPresent("value", storedValue)
     && storedValue != runTime.value()
     && runTime.timeName(storedValue) == runTime.timeName()
    )
    {
        char digits[32];
        std::snprintf(digits, sizeof(digits), "%.17g", storedValue);
        Info<< "Time value " << runTime.timeName() << " continued as "
            << digits << " (uniform/time)" << nl << endl;
        runTime.setTime(storedValue, runTime.timeIndex());
    }
}

// Fields written in ascii with fewer than 17 significant digits do not read
// back as the doubles the run held, so a restart from them continues only
// approximately (tests/test_coupling_restart.py uses 17 digits and binary)
if
(
    runTime.writeFormat() == IOstream::ASCII
 && IOstream::defaultPrecision() < 17
)
{
    Info<< "Note: system/controlDict has writeFormat ascii with"
        << " writePrecision " << IOstream::defaultPrecision()
        << ": a restart from these time directories continues only"
        << " approximately (writePrecision 17 or writeFormat binary restart"
        << " bit for bit)" << nl << endl;
}
