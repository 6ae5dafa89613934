/*  The reasoner protocol for SWI-Prolog: a Prolog brain in charge asks a KL that
    `snarpy reasoner FILE.snepslog` serves (the paper's second architecture; the protocol
    is written down in snarpy/pml/reasoner_protocol.py). It speaks over robotipc.pl as
    agent 1: robotipc:initialize([agent(1), q1(Q1), q2(Q2), prefix(P)]) first, with the
    queue numbers the reasoner was given (its --q1, --q2).

    kl_tell(+Text, -Derived)    assert SNePSLOG ("." believe, "!" infer forward);
                                Derived: what "!" newly derived
    kl_ask(+Query, -Answers)    the answers to a query, positive ones first
    kl_askif(+Wff, -Verdict)    yes, no, unknown (the world is open) or both
    kl_retract(+Wff, -Lost)     retract; Lost: what stopped being believed
    kl_perform(+Act, -Result)   perform an act; Result: "N acts (why it ended)"
    kl_bye                      the reasoner stops serving
    kl_request(+Kind, +Text, -Lines)  any request (Kind an atom: 'ASK', ...)

    Wffs go in as text and come back as SNePSLOG strings. A refused request throws
    reasoner(refused(What)), What naming <request>:LINE:COLUMN where the text is wrong.
*/

:- module(reasoner, [kl_tell/2, kl_ask/2, kl_askif/2, kl_retract/2, kl_perform/2,
                     kl_bye/0, kl_request/3]).

:- use_module(robotipc).

kl_tell(Text, Derived) :- kl_request('TELL', Text, Derived).
kl_ask(Query, Answers) :- kl_request('ASK', Query, Answers).
kl_retract(Wff, Lost) :- kl_request('RETRACT', Wff, Lost).
kl_askif(Wff, Verdict) :- kl_request('ASKIF', Wff, [Line]), atom_string(Verdict, Line).
kl_perform(Act, Result) :- kl_request('PERFORM', Act, [Result]).
kl_bye :- kl_request('BYE', "", _).

%   One request, one reply: its lines, then "END <Kind>", or instead "ERROR <Kind> ...".
kl_request(Kind, Text, Lines) :-
    text_to_string(Text, String),
    (   String == "" -> Message = Kind ; format(string(Message), "~w ~s", [Kind, String]) ),
    robotipc:send(Message),
    robotipc:receive(Reply),
    reply_lines(Reply, Kind, Lines).

reply_lines(Reply, Kind, _) :-
    format(string(Refused), "ERROR ~w ", [Kind]),
    string_concat(Refused, What, Reply), !,
    throw(reasoner(refused(What))).
reply_lines(Reply, Kind, Lines) :-
    split_string(Reply, "\n", "", Parts),
    append(Lines, [Last], Parts),
    format(string(End), "END ~w", [Kind]),
    (   Last == End -> true
    ;   throw(reasoner(refused(Reply)))  % not the reply to this request
    ).
