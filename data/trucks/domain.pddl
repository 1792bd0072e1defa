; Trucks that burn fuel by distance times their own burn rate, and carry
; packages whose weight adds to their load.  make.py simulates random
; problems of this domain and writes the *.trajectory files beside it (the
; format N-SAM and SAM publish); `evolt import pddl` turns them into
; states.pl, actions.pl and domain.pl.
(define (domain trucks)
  (:requirements :strips :typing :numeric-fluents)
  (:types truck location package - object)
  (:predicates
    (at ?t - truck ?l - location)
    (pkg-at ?p - package ?l - location)
    (in ?p - package ?t - truck)
    (road ?from ?to - location))
  (:functions
    (fuel ?t - truck)
    (slow_burn ?t - truck)
    (current_load ?t - truck)
    (weight ?p - package)
    (distance ?from ?to - location)
    (fuel-used))

  (:action drive
    :parameters (?t - truck ?from ?to - location)
    :precondition (and (at ?t ?from) (road ?from ?to)
                       (>= (fuel ?t) (* (distance ?from ?to) (slow_burn ?t))))
    :effect (and (not (at ?t ?from)) (at ?t ?to)
                 (decrease (fuel ?t) (* (distance ?from ?to) (slow_burn ?t)))
                 (increase (fuel-used) (distance ?from ?to))))

  (:action load
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (pkg-at ?p ?l))
    :effect (and (not (pkg-at ?p ?l)) (in ?p ?t)
                 (increase (current_load ?t) (weight ?p))))

  (:action unload
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (in ?p ?t))
    :effect (and (not (in ?p ?t)) (pkg-at ?p ?l)
                 (decrease (current_load ?t) (weight ?p))))

  (:action refuel
    :parameters (?t - truck ?l - location)
    :precondition (at ?t ?l)
    :effect (increase (fuel ?t) 10)))
